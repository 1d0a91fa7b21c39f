// The plan's energy curves at the canvas's resolution: a long run costs no more points than a short one.

import { test } from 'node:test';
import assert from 'node:assert/strict';
import { CurveTrace } from '../plot.js';

test('a trace keeps one point per pixel column, however many iterations it is given', () => {
  const trace = new CurveTrace(108, 2000, 4);
  trace.reset(2, 2000);
  for (let step = 0; step < 2000; step++) trace.add(step, [Math.cos(step / 100), step === 1000 ? NaN : step / 2000]);
  const lines = trace.polylines(58);
  assert.equal(lines.length, 2);
  assert.equal(lines[0].length, 101, 'columns 4..104');
  assert.equal(lines[0][0][0], 4);
  assert.equal(lines[0].at(-1)[0], 104);
  assert.ok(Math.abs(trace.range[0] + 1) < 1e-5 && trace.range[1] === 1, `${trace.range}`);
  assert.ok(lines[1].every(([, y]) => y >= 4 && y <= 54), 'every point inside the box');
  assert.equal(trace.count, 2000);
});

test('a flat or empty trace has a widened range, and every change moves its version', () => {
  const trace = new CurveTrace(100, 10);
  assert.deepEqual(trace.range, [0, 1]);
  trace.reset(1, 10);
  const v = trace.version;
  trace.add(3, [2]);
  assert.ok(trace.version > v);
  assert.deepEqual(trace.range, [1.5, 2.5]);
  assert.equal(trace.x(0), 4);
  assert.equal(trace.x(9), 96);
});
