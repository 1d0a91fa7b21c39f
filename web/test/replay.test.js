import { test } from 'node:test';
import assert from 'node:assert/strict';
import { Replay, framesPerTick, verdicts, termLabel } from '../replay.js';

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
  while (r.tick(3));
  assert.ok(r.atEnd && !r.playing);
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
  r.tick();
  assert.equal(r.index, 0, 'a paused replay does not move');
  assert.equal(r.current.step, 0);
});

test('an empty replay is harmless', () => {
  const r = new Replay();
  assert.equal(r.current, null);
  assert.ok(!r.toggle());
  assert.equal(r.step(1), 0);
});

test('frames per tick keep a replay near its length in seconds', () => {
  assert.equal(framesPerTick(60, 2, 60), 1);
  assert.equal(framesPerTick(1001, 2, 60), 9);
});

test('verdicts compare energies with thresholds', () => {
  const terms = [{ threshold: 0.5 }, { threshold: null }, { threshold: 1 }];
  assert.deepEqual(verdicts(terms, [0.2, 0.1, 3]), [true, null, false]);
  assert.deepEqual(verdicts(terms, undefined), [null, null, null]);
});

test('term labels', () => {
  assert.equal(termLabel({ kind: 'relation', concept: 'left', subjects: ['o1'], references: ['o2', 'o3'] }), 'left(o1 | o2, o3)');
  assert.equal(termLabel({ kind: 'shape', concept: 'circle', members: ['a', 'b'] }), 'circle(a, b)');
});
