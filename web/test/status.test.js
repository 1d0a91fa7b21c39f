import { test } from 'node:test';
import assert from 'node:assert/strict';
import { conceptsLine } from '../status-bar.js';
import { recordingBytes, savedLine } from '../record.js';

test('the welcome line counts the concepts and names the untrained ones', () => {
  assert.equal(conceptsLine([{ name: 'left', trained: true }, { name: 'near', trained: true }]), '2 concepts');
  assert.equal(conceptsLine([{ name: 'left', trained: true }, { name: 'near', trained: false }, { name: 'ring', trained: false }]), '3 concepts; not trained yet: near, ring');
  assert.equal(conceptsLine([]), '0 concepts');
});

test('a recording: its bytes from base64, and the line once saved', () => {
  const bytes = recordingBytes(Buffer.from([82, 82, 70, 50, 0, 255]).toString('base64'));
  assert.ok(bytes instanceof Uint8Array);
  assert.deepEqual([...bytes], [82, 82, 70, 50, 0, 255]);
  assert.equal(savedLine(2048, ''), 'saved a Rerun recording (2 KiB); open it with `rerun FILE.rrd`');
  assert.equal(savedLine(10 * 1024 + 700, ' of the plan and its execution'), 'saved a Rerun recording of the plan and its execution (11 KiB); open it with `rerun FILE.rrd`');
});
