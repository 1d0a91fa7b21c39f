import { test } from 'node:test';
import assert from 'node:assert/strict';
import { shortcutOf } from '../keys.js';

const onPage = { tagName: 'BODY' };
const action = (event, focus = onPage) => shortcutOf(event, focus)?.action ?? null;

test('Enter plans, except in a field or on a button; in the instruction box it plans', () => {
  assert.deepEqual(shortcutOf({ key: 'Enter' }, onPage), { action: 'plan', preventDefault: true });
  assert.equal(action({ key: 'Enter' }, { tagName: 'INPUT', inInstruction: true }), 'plan');
  assert.equal(action({ key: 'Enter' }, { tagName: 'INPUT' }), null);
  assert.equal(action({ key: 'Enter' }, { tagName: 'SELECT' }), null);
  assert.equal(action({ key: 'Enter' }, { tagName: 'BUTTON' }), null);
});

test('Escape cancels anywhere, and leaves the key to the browser', () => {
  for (const focus of [onPage, { tagName: 'INPUT' }, { tagName: 'TEXTAREA', inInstruction: true }]) {
    assert.deepEqual(shortcutOf({ key: 'Escape' }, focus), { action: 'cancel', preventDefault: false });
  }
});

test('the table keys: execute, undo, redo, replay, delete; none while typing', () => {
  assert.equal(action({ key: 'e' }), 'execute');
  assert.equal(action({ key: 'E' }), 'execute');
  assert.equal(action({ key: 'e', ctrlKey: true }), null);
  assert.equal(action({ key: 'z', ctrlKey: true }), 'undo');
  assert.equal(action({ key: 'z', metaKey: true }), 'undo');
  assert.equal(action({ key: 'Z', ctrlKey: true, shiftKey: true }), 'redo');
  assert.equal(action({ key: 'y', ctrlKey: true }), 'redo');
  assert.equal(action({ key: 'z' }), null);
  assert.equal(action({ key: ' ' }), 'play');
  assert.equal(action({ key: 'ArrowRight' }), 'step-forward');
  assert.equal(action({ key: 'ArrowLeft' }), 'step-back');
  assert.equal(action({ key: 'Delete' }), 'delete');
  assert.equal(action({ key: 'Backspace' }), 'delete');
  assert.equal(action({ key: 'x' }), null);
  for (const focus of [{ tagName: 'INPUT' }, { tagName: 'TEXTAREA' }, { tagName: 'INPUT', inInstruction: true }]) {
    for (const key of ['e', ' ', 'ArrowLeft', 'Backspace']) assert.equal(action({ key }, focus), null, `${key} in ${focus.tagName}`);
    assert.equal(action({ key: 'z', ctrlKey: true }, focus), null);
  }
  assert.ok(shortcutOf({ key: 'Delete' }, onPage).preventDefault);
});
