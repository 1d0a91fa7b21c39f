import { test } from 'node:test';
import assert from 'node:assert/strict';
import { fitView, toScreen, toWorld, zoomAt, panBy, footprint, screenRect, hitTest, onHandle, handlePixel } from '../view.js';

const ws = { x: [0.25, 0.75], y: [-0.5, 0.5] };
const cube = (id, x, y, s = 0.04) => ({ id, category: 'cube', color: 'red', size: [s, s, s], position: [x, y, s / 2], yaw: 0 });

test('robot at the top: screen down is +x, screen right is +y', () => {
  const v = fitView(ws, 1000, 600);
  const [sx0, sy0] = toScreen(v, [0.3, 0.0]);
  const [sx1, sy1] = toScreen(v, [0.6, 0.0]);
  assert.ok(sy1 > sy0, 'larger x is lower on screen');
  assert.equal(sx0, sx1);
  const [sxl] = toScreen(v, [0.3, -0.2]);
  const [sxr] = toScreen(v, [0.3, 0.2]);
  assert.ok(sxr > sxl, 'larger y is further right');
});

test('the workspace fits inside the view, centred', () => {
  const v = fitView(ws, 1000, 600, 20);
  const [l, t] = toScreen(v, [ws.x[0], ws.y[0]]);
  const [r, b] = toScreen(v, [ws.x[1], ws.y[1]]);
  assert.ok(l >= 19.99 && t >= 19.99 && r <= 980.01 && b <= 580.01);
  assert.ok(Math.abs(l + r - 1000) < 1e-9 && Math.abs(t + b - 600) < 1e-9);
});

test('toWorld inverts toScreen, through pan and zoom', () => {
  let v = fitView(ws, 800, 500);
  v = zoomAt(v, [123, 321], 1.7);
  v = panBy(v, -40, 25);
  for (const p of [[0.3, -0.4], [0.7, 0.45], [0.5, 0]]) {
    const q = toWorld(v, toScreen(v, p));
    assert.ok(Math.abs(q[0] - p[0]) < 1e-12 && Math.abs(q[1] - p[1]) < 1e-12);
  }
});

test('zooming keeps the pixel under the cursor on the same world point', () => {
  const v = fitView(ws, 800, 500);
  const pixel = [300, 200];
  const before = toWorld(v, pixel);
  const after = toWorld(zoomAt(v, pixel, 2.5), pixel);
  assert.ok(Math.abs(before[0] - after[0]) < 1e-12 && Math.abs(before[1] - after[1]) < 1e-12);
});

test('footprints turn with yaw and hit tests pick the topmost object', () => {
  const long = { ...cube('a', 0.5, 0), size: [0.1, 0.02, 0.02] };
  const f0 = footprint(long);
  assert.ok(Math.abs(f0.maxs[0] - f0.mins[0] - 0.1) < 1e-12);
  const f90 = footprint({ ...long, yaw: Math.PI / 2 });
  assert.ok(Math.abs(f90.maxs[1] - f90.mins[1] - 0.1) < 1e-9);
  const v = fitView(ws, 1000, 600);
  const objects = [cube('under', 0.5, 0, 0.1), cube('over', 0.5, 0, 0.04)];
  const center = toScreen(v, [0.5, 0]);
  assert.equal(hitTest(v, objects, center), 'over');
  const nearEdge = toScreen(v, [0.5, 0.04]);
  assert.equal(hitTest(v, objects, nearEdge), 'under');
  assert.equal(hitTest(v, objects, toScreen(v, [0.3, 0.4])), null);
  assert.equal(hitTest(v, objects, toScreen(v, [0.3, 0.4]), [[0.3, 0.4], [0.7, 0.4]]), 'under', 'hit tests follow given centres');
  const r = screenRect(v, footprint(objects[1]));
  assert.ok(r.width > 0 && r.height > 0);
});

test('the resize handle is the +x +y corner', () => {
  const v = fitView(ws, 1000, 600);
  const o = cube('a', 0.5, 0.1);
  const [hx, hy] = handlePixel(v, o);
  const corner = toScreen(v, [0.52, 0.12]);
  assert.ok(Math.abs(hx - corner[0]) < 1e-9 && Math.abs(hy - corner[1]) < 1e-9);
  assert.ok(onHandle(v, o, [hx + 3, hy - 3]));
  assert.ok(!onHandle(v, o, toScreen(v, [0.5, 0.1])));
});
