import { test } from 'node:test';
import assert from 'node:assert/strict';
import { randomLayout, mulberry32, WORKSPACE } from '../random-layout.js';
import { footprint } from '../view.js';

const overlap = (a, b) => {
  const p = footprint(a);
  const q = footprint(b);
  return p.mins[0] < q.maxs[0] && q.mins[0] < p.maxs[0] && p.mins[1] < q.maxs[1] && q.mins[1] < p.maxs[1];
};

test('the generator is seeded: the same seed gives the same numbers', () => {
  const a = mulberry32(7);
  const b = mulberry32(7);
  const c = mulberry32(8);
  const xs = [a(), a(), a()];
  assert.deepEqual(xs, [b(), b(), b()]);
  assert.notDeepEqual(xs, [c(), c(), c()]);
  for (const x of xs) assert.ok(x >= 0 && x < 1);
});

test('random layouts are version-1 scenes of boxes inside the workspace, none overlapping', () => {
  for (let seed = 0; seed < 200; seed++) {
    const count = 2 + (seed % 6);
    const scene = randomLayout(mulberry32(seed), { count });
    assert.equal(scene.version, 1);
    assert.deepEqual(scene.workspace, WORKSPACE);
    assert.equal(scene.objects.length, count, `seed ${seed}`);
    scene.objects.forEach((o, i) => {
      assert.equal(o.id, `o${i + 1}`);
      assert.equal(typeof o.color, 'string');
      assert.equal(typeof o.category, 'string');
      assert.equal(o.size.length, 3);
      assert.equal(o.position.length, 3);
      assert.ok(Math.abs(o.position[2] - o.size[2] / 2) < 1e-12, 'resting on the table');
      const f = footprint(o);
      assert.ok(f.mins[0] >= WORKSPACE.x[0] && f.maxs[0] <= WORKSPACE.x[1], `seed ${seed}: ${o.id} inside along x`);
      assert.ok(f.mins[1] >= WORKSPACE.y[0] && f.maxs[1] <= WORKSPACE.y[1], `seed ${seed}: ${o.id} inside along y`);
      for (const other of scene.objects.slice(i + 1)) assert.ok(!overlap(o, other), `seed ${seed}: ${o.id} and ${other.id} overlap`);
    });
  }
});

test('layouts vary with the seed and reproduce with it', () => {
  assert.deepEqual(randomLayout(mulberry32(3)), randomLayout(mulberry32(3)));
  assert.notDeepEqual(randomLayout(mulberry32(3)), randomLayout(mulberry32(4)));
  const colors = new Set();
  const categories = new Set();
  for (let seed = 0; seed < 30; seed++) {
    for (const o of randomLayout(mulberry32(seed)).objects) {
      colors.add(o.color);
      categories.add(o.category);
    }
  }
  assert.ok(colors.size >= 5 && categories.size >= 4);
});

test('a table too small for every box gets fewer boxes, still apart and with ids in order', () => {
  const workspace = { x: [0, 0.2], y: [0, 0.2] };
  const scene = randomLayout(mulberry32(1), { count: 30, workspace });
  assert.ok(scene.objects.length > 0 && scene.objects.length < 30);
  scene.objects.forEach((o, i) => {
    assert.equal(o.id, `o${i + 1}`);
    for (const other of scene.objects.slice(i + 1)) assert.ok(!overlap(o, other));
  });
});
