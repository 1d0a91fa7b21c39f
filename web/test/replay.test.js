import { test } from 'node:test';
import assert from 'node:assert/strict';
import { Replay, REPLAY_SPEEDS, speedLabel, verdictsOf, goalCenters, actionLines, termLabel } from '../replay.js';

const frames = (n) => Array.from({ length: n }, (_, step) => ({ step, centers: [[0.5, step / 100]], term_energies: [1 / (step + 1)], prior_energy: 0, total: 1 / (step + 1) }));

test('a live replay follows the stream, then replays from the start', () => {
  const r = new Replay();
  r.reset();
  r.append(frames(5));
  assert.equal(r.index, 4);
  r.append(frames(3));
  assert.equal(r.index, 7);
  r.finish(true);
  assert.equal(r.index, 0);
  assert.ok(r.playing);
  for (let t = 0; r.playing && t < 10000; t += 16) r.tick(t);
  assert.ok(r.atEnd && !r.playing);
});

/** A replay of `n` streamed frames, ended (`autoplay`: playing from the first). */
function streamed(n, autoplay) {
  const r = new Replay();
  r.reset();
  r.append(frames(n));
  r.finish(autoplay);
  return r;
}

test('a playing replay follows the wall clock at the speed picked, skipping what it had no time to draw', () => {
  const r = streamed(101, false);
  r.seek(0);
  r.setSpeed(50);
  r.toggle();
  r.tick(1000);
  assert.equal(r.index, 0, 'the first tick starts the clock');
  r.tick(1500);
  assert.equal(r.index, 25, '0.5 s at 50 steps/s');
  // A page that drew nothing for a second is where the clock says, not one step further.
  r.tick(2500);
  assert.equal(r.index, 75);
  r.setSpeed(10);
  r.tick(2600);
  assert.equal(r.index, 75, 'a new speed goes on from where it is');
  r.tick(3600);
  assert.equal(r.index, 85);
  assert.ok(r.playing);
  assert.ok(r.tick(10000), 'reaching the end is a change');
  assert.ok(r.atEnd && !r.playing, 'it stops at its last frame, and says so');
});

test('auto plays any run in a few seconds; unknown speeds are auto', () => {
  const r = streamed(2000, true);
  r.tick(0);
  r.tick(1000);
  assert.ok(Math.abs(r.index - 2000 / 3) < 2, `${r.index}`);
  r.setSpeed('fast');
  assert.equal(r.speed, 'auto');
  assert.equal(speedLabel(50), '50 steps/s');
  assert.ok(REPLAY_SPEEDS.includes('auto') && REPLAY_SPEEDS.includes(1000));
});

test('seek, step and toggle', () => {
  const r = new Replay();
  r.reset();
  r.append(frames(10));
  r.finish(false);
  assert.equal(r.seek(4.4), 4);
  assert.equal(r.step(1), 5);
  assert.equal(r.step(-10), 0);
  assert.equal(r.seek(99), 9);
  assert.ok(r.toggle(), 'playing from the end restarts');
  assert.equal(r.index, 0);
  assert.ok(!r.toggle());
  r.tick(0);
  r.tick(5000);
  assert.equal(r.index, 0, 'a paused replay does not move');
  assert.equal(r.current.step, 0);
});

test('an empty replay is harmless', () => {
  const r = new Replay();
  assert.equal(r.current, null);
  assert.ok(!r.toggle());
  assert.equal(r.step(1), 0);
});

test('badges are the core\'s verdicts, never recomputed from energies', () => {
  assert.deepEqual(verdictsOf(3, [true, false, true]), [true, false, true]);
  assert.deepEqual(verdictsOf(3, [true]), [true, null, null]);
  assert.deepEqual(verdictsOf(2, undefined), [null, null]);
});

test('the goal centres come from plan.goal by id, and actions read in order', () => {
  const scene = { objects: [{ id: 'a', position: [0.4, 0.1, 0.02] }, { id: 'b', position: [0.5, -0.2, 0.02] }] };
  const plan = {
    goal: { objects: [{ id: 'b', position: [0.6, 0.3, 0.02], yaw: 0 }, { id: 'a', position: [0.4, 0.1, 0.02], yaw: 0 }] },
    actions: [
      { pick: 'b', place: { position: [0.7, 0.0, 0.02], yaw: 0 }, temporary: true },
      { pick: 'b', place: { position: [0.6, 0.3, 0.02], yaw: 0 } },
    ],
  };
  assert.deepEqual(goalCenters(plan, scene), [[0.4, 0.1], [0.6, 0.3]]);
  assert.deepEqual(goalCenters({ goal: { objects: [] } }, scene), [[0.4, 0.1], [0.5, -0.2]]);
  const lines = actionLines(plan);
  assert.equal(lines.length, 2);
  assert.match(lines[0], /^1\. pick b → place at \(0\.700, 0\.000\) \(temporary put-down/);
  assert.equal(lines[1], '2. pick b → place at (0.600, 0.300)');
});

test('term labels', () => {
  assert.equal(termLabel({ kind: 'relation', concept: 'left', subjects: ['o1'], references: ['o2', 'o3'] }), 'left(o1 | o2, o3)');
  assert.equal(termLabel({ kind: 'shape', concept: 'circle', members: ['a', 'b'] }), 'circle(a, b)');
});
