import { test } from 'node:test';
import assert from 'node:assert/strict';
import { armStatusLine } from '../arm-panel.js';

test('the arm status line says what the telemetry says, and a fault loudly', () => {
  assert.equal(armStatusLine({ connected: false }), 'not connected (no telemetry)');
  const line = armStatusLine({ connected: true, age_ms: 4.2, robot_mode: 7, safety_mode: 1, tcp_table_m: [0.5, 0, 0.3], armed_by: 'tab-2', fault: null, scene_known: true, next_program: 1, n_programs: 2 });
  assert.equal(line, 'telemetry 4 ms old · robot mode 7 · safety mode 1 · tool at 0.500, 0.000, 0.300 m · armed by tab-2 · program 2 of 2');
  const fault = armStatusLine({ connected: true, age_ms: 2, robot_mode: 7, safety_mode: 3, armed_by: null, fault: 'protective stop', scene_known: false, next_program: 0, n_programs: 0 });
  assert.match(fault, /not armed · FAULT: protective stop · the scene is unknown until seen again$/);
});
