import { test } from 'node:test';
import assert from 'node:assert/strict';
import { Replay } from '../replay.js';
import { shownCenters, boxStyle, pathThrough, arrowPath, selectionLine, ghostGoal, goalKey } from '../table.js';

const scene = {
  workspace: { x: [0.25, 0.75], y: [-0.5, 0.5] },
  objects: [
    { id: 'a', category: 'cube', color: 'red', position: [0.4, 0.1, 0.02], size: [0.04, 0.04, 0.04], yaw: 0 },
    { id: 'b', category: 'bowl', color: 'blue', position: [0.6, -0.2, 0.02], size: [0.1, 0.1, 0.04], yaw: 0 },
  ],
};
const plan = {
  result: {
    best_chain: 1,
    chains: [{ centers: [[0.3, 0], [0.6, -0.2]] }, { centers: [[0.5, 0.3], [0.6, -0.2]] }],
    goal: { objects: [{ id: 'a', position: [0.51, 0.31, 0.02] }] },
  },
  chosen: 1,
};

test('the table shows the execution, else the goal or an end, else the replay, else the scene', () => {
  const replay = new Replay();
  replay.reset();
  replay.append([{ centers: [[0.45, 0.05], [0.6, -0.2]] }, { centers: [[0.5, 0.3], [0.6, -0.2]] }]);
  replay.finish(false);
  // The scene's own without a plan.
  assert.deepEqual(shownCenters({ frame: null, plan: null, replay, scene }), [[0.4, 0.1], [0.6, -0.2]]);
  // At the end of the done plan on the ★ chain: its goal (an object it does not list stays).
  assert.deepEqual(shownCenters({ frame: null, plan, replay, scene }), [[0.51, 0.31], [0.6, -0.2]]);
  // Another chain: its raw end.
  assert.deepEqual(shownCenters({ frame: null, plan: { ...plan, chosen: 0 }, replay, scene }), [[0.3, 0], [0.6, -0.2]]);
  // Mid-replay: the frame shown.
  replay.seek(0);
  assert.deepEqual(shownCenters({ frame: null, plan, replay, scene }), [[0.45, 0.05], [0.6, -0.2]]);
  // An execution's frame wins over all of it; an object it lacks keeps its centre.
  const frame = { objects: [{ id: 'b', position: [0.7, 0.2, 0.02] }] };
  assert.deepEqual(shownCenters({ frame, plan, replay, scene }), [[0.4, 0.1], [0.7, 0.2]]);
});

test('boxes: round kinds rounded, a ring an outline, the rest filled', () => {
  const rect = { left: 0, top: 0, width: 40, height: 20 };
  const cube = boxStyle({ category: 'cube', color: 'red' }, rect);
  assert.equal(cube.rx, 3);
  assert.ok(!cube.ring);
  assert.equal(cube.fill, 'rgba(220, 50, 47, 0.92)');
  assert.equal(cube.strokeWidth, 1);
  assert.equal(boxStyle({ category: 'Bowls', color: 'red' }, rect).rx, 10, 'plural and capitals are the same kind');
  const ring = boxStyle({ category: 'ring', color: 'red' }, rect);
  assert.ok(ring.ring);
  assert.equal(ring.fill, 'none');
  assert.equal(ring.stroke, 'rgb(220, 50, 47)');
  assert.ok(Math.abs(ring.strokeWidth - 0.18 * 20) < 1e-12, 'a ring is drawn 18 % of its short side thick');
  assert.equal(boxStyle({ category: 'ring', color: 'red' }, { width: 4, height: 4 }).strokeWidth, 3);
});

test('paths: a polyline and an arrow with its head', () => {
  assert.equal(pathThrough([[1, 2], [3, 4], [5, 6]]), 'M 1 2 L 3 4 L 5 6');
  assert.equal(pathThrough([]), '');
  // A rightward arrow: both head strokes end behind its tip, one above and one below.
  const d = arrowPath([0, 0], [10, 0], 4);
  const numbers = d.match(/-?\d+(\.\d+)?(e-?\d+)?/g).map(Number);
  assert.deepEqual(numbers.slice(0, 4), [0, 0, 10, 0]);
  const [, , wing1x, wing1y, , , wing2x, wing2y] = numbers.slice(4);
  assert.ok(Math.abs(wing1x - (10 - 4 * Math.cos(0.5))) < 1e-12 && Math.abs(wing2x - wing1x) < 1e-12);
  assert.ok(Math.abs(wing1y - 4 * Math.sin(0.5)) < 1e-12 && Math.abs(wing2y + 4 * Math.sin(0.5)) < 1e-12);
});

test('the selection line, and the goal the 3D view ghosts', () => {
  assert.equal(selectionLine(undefined), '');
  assert.equal(selectionLine(scene.objects[0]), 'a: red cube, x 0.400 y 0.100, size 0.040 × 0.040');
  assert.equal(ghostGoal(null, null, scene), null);
  const goal = ghostGoal(null, plan, scene);
  assert.deepEqual(goal.objects.map((o) => o.position), [[0.51, 0.31, 0.02], [0.6, -0.2, 0.02]]);
  assert.deepEqual(scene.objects[0].position, [0.4, 0.1, 0.02], 'the scene itself is kept');
  const executed = { goal: { objects: [] } };
  assert.equal(ghostGoal(executed, plan, scene), executed.goal);
  assert.equal(goalKey(null), '');
  assert.equal(goalKey(goal), goalKey(ghostGoal(null, plan, scene)));
  assert.notEqual(goalKey(goal), goalKey(scene));
});
