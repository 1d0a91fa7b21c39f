import { test } from 'node:test';
import assert from 'node:assert/strict';
import { armStatusLine, calibrationLine, previewLine, tokenLeft } from '../arm-panel.js';

test('the arm status line says what the telemetry says, and a fault loudly', () => {
  assert.equal(armStatusLine({ connected: false }), 'not connected (no telemetry)');
  const line = armStatusLine({ connected: true, age_ms: 4.2, robot_mode: 7, safety_mode: 1, tcp_table_m: [0.5, 0, 0.3], armed_by: 'tab-2', fault: null, scene_known: true, next_program: 1, n_programs: 2 });
  assert.equal(line, 'telemetry 4 ms old · robot mode code 7 · safety mode code 1 · tool at 0.500, 0.000, 0.300 m · armed by tab-2 · step 2 of 2');
  const named = armStatusLine({ connected: true, age_ms: 4.2, robot_mode: 7, robot_mode_name: 'RUNNING', safety_mode: 1, safety_mode_name: 'NORMAL', armed_by: null, running_for: 'tab-3', fault: null, scene_known: true, next_program: 0, n_programs: 2 });
  assert.equal(named, 'telemetry 4 ms old · robot mode RUNNING · safety mode NORMAL · not armed · running for tab-3 · step 1 of 2');
  const fault = armStatusLine({ connected: true, age_ms: 2, robot_mode: 7, safety_mode: 3, armed_by: null, fault: 'protective stop', scene_known: false, next_program: 0, n_programs: 0 });
  assert.match(fault, /not armed · FAULT: protective stop · the scene is unknown until seen again$/);
});

test('the calibration line counts the touched points and judges the fit', () => {
  const point = (robot, residual) => ({ table_m: [0.25, -0.5, 0], robot_m: robot, residual_m: residual });
  assert.equal(calibrationLine({ points: [point(null, null), point([0.3, -0.5, 0], null)], max_residual_m: null, valid: false }), '1 of 2 points touched · touch at least 3 to fit');
  const good = { points: [point([0, 0, 0], 0.001), point([0, 0, 0], 0.0005), point([0, 0, 0], 0.0012), point(null, null)], max_residual_m: 0.0012, valid: true };
  assert.equal(calibrationLine(good), '3 of 4 points touched · largest residual 1.2 mm · good');
  const tilted = { ...good, tilt_deg: 6.04, valid: false, problem: 'the fitted table is tilted 6.0° against the base\'s z axis (at most 3.0°)' };
  assert.equal(calibrationLine(tilted), "3 of 4 points touched · largest residual 1.2 mm · table tilted 6.0° · the fitted table is tilted 6.0° against the base's z axis (at most 3.0°)");
});

test('the preview line says what ran of the preview, and when it is the way home', () => {
  const step = (index, object_id) => ({ index, object_id, predicted_s: 2, path_table_m: [], script: '' });
  const p = { digest: 'abcdef0123456789', programs: [step(0, 'o1'), step(1, 'o2'), step(2, null)], total_s: 6.04, calibration_residual_m: 0.0012 };
  assert.equal(previewLine(p, []), '3 steps, 6.0 s predicted; calibration residual 1.2 mm; digest abcdef012345…; nothing has moved yet');
  assert.equal(previewLine(p, [0]), '3 steps, 6.0 s predicted; calibration residual 1.2 mm; digest abcdef012345…; step 1 ran, 2 left');
  assert.match(previewLine(p, [0, 1]), /; steps 1, 2 ran, 1 left$/);
  const home = { ...p, programs: [step(0, null)], total_s: 3 };
  assert.match(previewLine(home, []), /^the way home: 1 step, 3\.0 s predicted;/);
});

test('the token counts down from its expiry and is gone once it runs out', () => {
  assert.equal(tokenLeft(60000, 0), 'armed: 60 s left');
  assert.equal(tokenLeft(60000, 59001), 'armed: 1 s left');
  assert.equal(tokenLeft(60000, 60000), null);
  assert.equal(tokenLeft(60000, 61000), null);
});
