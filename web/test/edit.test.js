import { test } from 'node:test';
import assert from 'node:assert/strict';
import * as edit from '../edit.js';
import { History } from '../history.js';
import { footprint } from '../view.js';

const scene = () => ({
  version: 1,
  workspace: { x: [0.25, 0.75], y: [-0.5, 0.5] },
  objects: [
    { id: 'o1', category: 'cube', color: 'red', size: [0.04, 0.04, 0.04], position: [0.4, 0.0, 0.02], yaw: 0 },
    { id: 'o2', category: 'bowl', color: 'blue', size: [0.1, 0.1, 0.05], position: [0.6, 0.2, 0.025], yaw: 0 },
  ],
});

const inside = (s, o) => {
  const f = footprint(o);
  return f.mins[0] >= s.workspace.x[0] - 1e-12 && f.maxs[0] <= s.workspace.x[1] + 1e-12 && f.mins[1] >= s.workspace.y[0] - 1e-12 && f.maxs[1] <= s.workspace.y[1] + 1e-12;
};

test('edits return new scenes and leave the old one untouched', () => {
  const s = scene();
  const copy = JSON.parse(JSON.stringify(s));
  edit.moveObject(s, 'o1', [0.5, 0.3]);
  edit.resizeObject(s, 'o1', [0.2, 0.2]);
  edit.addObject(s, { category: 'ring', color: 'green', size: [0.05, 0.05, 0.01] });
  edit.deleteObject(s, 'o1');
  assert.deepEqual(s, copy);
});

test('moving clamps the footprint inside the workspace', () => {
  const moved = edit.moveObject(scene(), 'o2', [2.0, -3.0]);
  const o = moved.objects[1];
  assert.ok(inside(moved, o));
  assert.ok(Math.abs(o.position[0] - 0.7) < 1e-12 && Math.abs(o.position[1] + 0.45) < 1e-12);
});

test('resizing keeps a minimum size and stays on the table', () => {
  const tiny = edit.resizeObject(scene(), 'o1', [0, -1]);
  assert.deepEqual(tiny.objects[0].size.slice(0, 2), [0.01, 0.01]);
  const big = edit.resizeObject(scene(), 'o2', [0.3, 0.4]);
  assert.ok(inside(big, big.objects[1]));
});

test('added objects get fresh ids and a free spot; duplicates copy the attributes', () => {
  const { scene: s1, id } = edit.addObject(scene(), { category: 'star', color: 'orange', size: [0.05, 0.05, 0.02] });
  assert.equal(id, 'o3');
  const added = s1.objects.find((o) => o.id === 'o3');
  assert.ok(inside(s1, added));
  for (const other of s1.objects.filter((o) => o.id !== 'o3')) {
    const a = footprint(added);
    const b = footprint(other);
    const overlap = a.mins[0] < b.maxs[0] && b.mins[0] < a.maxs[0] && a.mins[1] < b.maxs[1] && b.mins[1] < a.maxs[1];
    assert.ok(!overlap, 'a new object overlaps nothing');
  }
  const { scene: s2, id: dup } = edit.duplicateObject(s1, 'o2');
  const copy = s2.objects.find((o) => o.id === dup);
  assert.equal(dup, 'o4');
  assert.equal(copy.category, 'bowl');
  assert.equal(copy.color, 'blue');
  assert.deepEqual(copy.size, [0.1, 0.1, 0.05]);
  assert.equal(edit.duplicateObject(s1, 'nope').id, null);
});

test('ids skip taken ones', () => {
  const s = scene();
  s.objects[1].id = 'o3';
  assert.equal(edit.nextId(s), 'o4');
});

test('applyCenters and centersOf round-trip', () => {
  const s = edit.applyCenters(scene(), [[0.3, -0.1], [0.7, 0.3]]);
  assert.deepEqual(edit.centersOf(s), [[0.3, -0.1], [0.7, 0.3]]);
  assert.equal(s.objects[0].position[2], 0.02, 'z is kept');
});

test('history undoes and redoes, and a new edit clears the redo list', () => {
  const h = new History('a');
  h.push('b');
  h.push('c');
  assert.equal(h.undo(), 'b');
  assert.equal(h.undo(), 'a');
  assert.ok(!h.canUndo);
  assert.equal(h.undo(), 'a');
  assert.equal(h.redo(), 'b');
  h.push('d');
  assert.ok(!h.canRedo);
  assert.equal(h.undo(), 'b');
  const limited = new History(0, 3);
  for (let i = 1; i <= 10; i++) limited.push(i);
  let n = 0;
  while (limited.canUndo) {
    limited.undo();
    n++;
  }
  assert.equal(n, 3);
});
