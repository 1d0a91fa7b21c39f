import { test } from 'node:test';
import assert from 'node:assert/strict';
import { badgeOf, frameCenters, yawOf, executedScene, offTable, executeSettings, executionSummary, capsuleTransform, frustumCorners, newExecution, applyExecuteMessage, shownFrame, togglePlayback, advancePlayback, simTimeLine, roundsLine, termVerdict, runLine, REPLACED_BY_PLAN } from '../execution.js';

const PLAN = { id: 7, text: 'put the red cube left of the blue cube', terms: [] };

const report = (over = {}) => ({
  index: 0, round: 1, pick: 'r', outcome: 'placed', target: { position: [0.5, 0, 0.02], yaw: 0 },
  error_xy_m: 0.002, error_yaw_deg: 1, tilt_deg: 0.5, disturbed: [], collisions: [], sim_s: 5.2, n_steps: 1248, ...over,
});

/** Rotates vector `v` by unit quaternion `[x, y, z, w]`. */
function rotate([x, y, z, w], v) {
  const u = [x, y, z];
  const cross = (a, b) => [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]];
  const t = cross(u, v).map((c) => 2 * c);
  const ut = cross(u, t);
  return v.map((vi, i) => vi + w * t[i] + ut[i]);
}

test('badges name the outcome, what was knocked and the errors', () => {
  assert.equal(badgeOf(report()).kind, 'placed');
  assert.equal(badgeOf(report()).label, 'r placed');
  const knocked = badgeOf(report({ disturbed: [{ id: 'b', moved_m: 0.02 }], collisions: [{ link: 'cup', id: 'b', sim_s: 3 }] }));
  assert.deepEqual(knocked.knocked, ['b']);
  assert.match(knocked.label, /knocked b/);
  assert.match(knocked.title, /moved b by 20\.0 mm/);
  assert.match(knocked.title, /the cup touched b/);
  const far = badgeOf(report({ outcome: 'unreachable', reason: 'no inverse kinematics', round: 2, index: 3 }));
  assert.equal(far.kind, 'unreachable');
  assert.match(far.title, /action 4 \(round 2\)/);
  assert.match(far.title, /why: no inverse kinematics/);
  assert.equal(badgeOf(report({ outcome: 'exploded' })).kind, 'unknown');
});

test('a frame moves the objects it has and leaves the others', () => {
  const scene = { objects: [{ id: 'a', position: [0.4, 0.1, 0.02] }, { id: 'b', position: [0.6, -0.2, 0.02] }] };
  const frame = { objects: [{ id: 'b', position: [0.5, 0.0, 0.3], rotation_xyzw: [0, 0, 0, 1] }] };
  assert.deepEqual(frameCenters(frame, scene), [[0.4, 0.1], [0.5, 0.0]]);
  assert.deepEqual(frameCenters(null, scene), [[0.4, 0.1], [0.6, -0.2]]);
});

test('the yaw of a turn about z is recovered from its quaternion', () => {
  for (const yaw of [0, 0.3, -1.2, 3.0]) {
    const q = [0, 0, Math.sin(yaw / 2), Math.cos(yaw / 2)];
    assert.ok(Math.abs(yawOf(q) - yaw) < 1e-12, `${yaw}`);
  }
});

test('the executed scene keeps each object but its pose, and drops the ones off the table', () => {
  const current = { version: 1, workspace: { x: [0.25, 0.75], y: [-0.5, 0.5] }, objects: [
    { id: 'a', category: 'cube', color: 'red', rgb: [200, 10, 10], size: [0.04, 0.04, 0.04], position: [0.4, 0.1, 0.02], yaw: 0 },
    { id: 'b', category: 'bowl', color: 'blue', size: [0.1, 0.1, 0.05], position: [0.6, -0.2, 0.025], yaw: 0 },
  ] };
  const execution = {
    scene: { version: 1, workspace: current.workspace, objects: [{ id: 'a', category: 'cube', color: 'red', size: [0.04, 0.04, 0.04], position: [0.5, 0.05, 0.0199], yaw: 0.25 }] },
    final: [{ id: 'a', on_table: true }, { id: 'b', on_table: false }],
  };
  const next = executedScene(current, execution);
  assert.equal(next.objects.length, 1);
  assert.deepEqual(next.objects[0].position, [0.5, 0.05, 0.0199]);
  assert.equal(next.objects[0].yaw, 0.25);
  assert.deepEqual(next.objects[0].rgb, [200, 10, 10], 'what the physics does not know stays');
  assert.deepEqual(current.objects[0].position, [0.4, 0.1, 0.02], 'the old scene is untouched');
  assert.deepEqual(offTable(execution), ['b']);
});

test('the page sends only settings the server takes', () => {
  assert.deepEqual(executeSettings({ loop: 'closed', speed: '8', doneIou: '0.5', retryRounds: '2' }), { loop: 'closed', speed: 8, done_iou: 0.5, max_retry_rounds: 2 });
  assert.deepEqual(executeSettings({ loop: 'sideways', speed: 100, doneIou: 'x', retryRounds: 7 }), { loop: 'open', speed: 8, done_iou: 0.5, max_retry_rounds: 2 });
  assert.equal(executeSettings({ speed: 0 }).speed, 0.25);
});

test('the summary counts placed actions, rounds, holding terms and lost objects', () => {
  const execution = { actions: [report(), report({ outcome: 'dropped' })], rounds: 2, sim_s: 12.34, final: [{ id: 'g', on_table: false }] };
  assert.equal(executionSummary(execution, [{ holds: true }, { holds: false }]),
    'executed: 1/2 actions placed in 2 rounds, 1/2 terms hold on the executed scene; off the table: g (12.3 s simulated)');
});

test('a capsule cylinder is turned from +y onto its axis and centred between its ends', () => {
  const cases = [[[0, 0, 0], [0, 0, 1]], [[0.1, 0.2, 0.3], [0.5, -0.1, 0.2]], [[0, 0, 0], [0, -2, 0]], [[0, 0, 0], [0, 3, 0]]];
  for (const [a, b] of cases) {
    const { center, length, quaternion } = capsuleTransform(a, b);
    const d = [b[0] - a[0], b[1] - a[1], b[2] - a[2]];
    assert.ok(Math.abs(length - Math.hypot(...d)) < 1e-12);
    const axis = rotate(quaternion, [0, length, 0]);
    axis.forEach((v, i) => assert.ok(Math.abs(v - d[i]) < 1e-9, `${a} → ${b}: ${axis}`));
    center.forEach((v, i) => assert.ok(Math.abs(v - (a[i] + b[i]) / 2) < 1e-12));
  }
});

test('the frustum of a camera looking straight down meets the table in its footprint', () => {
  const camera = { width: 640, height: 480, fx: 450, fy: 450, cx: 320, cy: 240, depth_scale: 0.001,
    camera_to_world: [[0, -1, 0, 0.5], [-1, 0, 0, 0], [0, 0, -1, 0.68], [0, 0, 0, 1]] };
  const corners = frustumCorners(camera, 0);
  const halfAcross = 320 / 450 * 0.68;
  const halfAlong = 240 / 450 * 0.68;
  // Pixel (0, 0): image left is world +y, image up is world +x.
  assert.ok(Math.abs(corners[0][0] - (0.5 + halfAlong)) < 1e-12 && Math.abs(corners[0][1] - halfAcross) < 1e-12, `${corners[0]}`);
  assert.ok(corners.every((c) => Math.abs(c[2]) < 1e-12));
});

test('an execution collects its messages: actions and goal, frames, reports, rounds, the result', () => {
  const ex = newExecution(3, { loop: 'closed', speed: 2 }, PLAN);
  assert.equal(ex.status, 'running');
  assert.equal(applyExecuteMessage(ex, { type: 'execute_started', actions: [{ pick: 'r' }], goal: { objects: [] } }), 'started');
  assert.deepEqual(ex.actions, [{ pick: 'r' }]);
  assert.equal(applyExecuteMessage(ex, { type: 'sim_frame', sim_s: 0.1 }), 'frame');
  applyExecuteMessage(ex, { type: 'sim_frame', sim_s: 0.2 });
  assert.equal(ex.frames.length, 2);
  assert.equal(applyExecuteMessage(ex, { type: 'action_done', report: report() }), 'action');
  assert.equal(applyExecuteMessage(ex, { type: 'execution_round', round: 2, retries: ['r', 'g'] }), 'round');
  assert.equal(ex.badges.length, 1);
  assert.equal(roundsLine(ex.rounds), 'round 2 retries r, g');
  assert.equal(roundsLine([...ex.rounds, { round: 3, retries: ['g'] }]), 'round 2 retries r, g; round 3 retries g');
  assert.equal(applyExecuteMessage(ex, { type: 'executed', execution: { sim_s: 3 }, terms: [{ holds: true }] }), 'done');
  assert.deepEqual(ex.terms, [{ holds: true }]);
  assert.equal(applyExecuteMessage(ex, { type: 'cancelled' }), 'cancelled');
  assert.equal(applyExecuteMessage(ex, { type: 'welcome' }), 'ignored');
  assert.equal(ex.status, 'running', 'the status is the caller\'s');
});

test('the frame shown: the latest, or the one scrubbed to, clamped', () => {
  const ex = newExecution(1, {}, PLAN);
  assert.equal(shownFrame(ex), null);
  assert.equal(shownFrame(null), null);
  ex.frames = [0, 1, 2].map((k) => ({ sim_s: k / 4 }));
  assert.equal(shownFrame(ex), ex.frames[2]);
  ex.index = 1;
  assert.equal(shownFrame(ex), ex.frames[1]);
  ex.index = 9;
  assert.equal(shownFrame(ex), ex.frames[2]);
  assert.equal(simTimeLine(ex.frames[1]), '0.3 s simulated');
});

test('the replay of an execution plays at 30 frames a second and stops at its last frame', () => {
  const ex = newExecution(1, {}, PLAN);
  ex.frames = [0, 1, 2, 3].map((k) => ({ sim_s: k }));
  assert.ok(!advancePlayback(ex, 1000), 'not while paused');
  assert.ok(togglePlayback(ex), 'playing from the latest starts at the first frame');
  assert.equal(ex.index, 0);
  assert.ok(!advancePlayback(ex, 1000), 'the first tick starts the clock');
  assert.ok(!advancePlayback(ex, 1020), 'too soon for the next frame');
  assert.ok(advancePlayback(ex, 1034));
  assert.equal(ex.index, 1);
  // A page that drew nothing for 70 ms shows the frame the clock has reached, the last one.
  assert.ok(advancePlayback(ex, 1100));
  assert.equal(ex.index, 3);
  assert.ok(!ex.playing, 'it stopped at the last frame');
  assert.ok(togglePlayback(ex) && ex.index === 0, 'from the end it starts again');
  ex.index = 2;
  assert.ok(!togglePlayback(ex) && ex.index === 2, 'pausing keeps the frame');
  assert.ok(togglePlayback(ex) && ex.index === 2, 'and playing on resumes there');
});

test('a term judged on the executed scene: its line, badge and title', () => {
  const held = termVerdict({ holds: true, energy: 0.01234, threshold: 0.5, off_table: [], held_on_plan: true }, 'left(a | b)');
  assert.deepEqual(held, { line: 'left(a | b): energy 0.012 (threshold 0.500) ', kind: 'ok', text: 'holds', title: 'it held on the plan' });
  const broken = termVerdict({ holds: false, energy: 2, threshold: 0.5, off_table: ['a', 'c'], held_on_plan: false }, 'left');
  assert.equal(broken.kind, 'bad');
  assert.equal(broken.text, 'broken: a, c off the table');
  assert.equal(broken.title, 'it did not hold on the plan either');
  assert.equal(termVerdict({ holds: false, energy: 2, threshold: 0.5, off_table: [], held_on_plan: true }, 'x').text, 'broken');
});

test('a run belongs to its plan: messages of another plan, or after it ended on the page, are not taken', () => {
  const ex = newExecution(3, {}, PLAN);
  assert.equal(ex.planId, 7);
  assert.equal(runLine(ex), `running plan "${PLAN.text}"…`);
  assert.equal(applyExecuteMessage(ex, { type: 'executed', plan_id: 8, execution: {}, terms: [] }), 'ignored', 'another plan\'s run');
  assert.equal(ex.result, null);
  assert.equal(applyExecuteMessage(ex, { type: 'execute_started', plan_id: 7, actions: [], goal: null }), 'started');
  ex.status = 'cancelled';
  ex.why = REPLACED_BY_PLAN;
  assert.equal(applyExecuteMessage(ex, { type: 'sim_frame', sim_s: 1 }), 'ignored', 'nothing after it ended');
  assert.equal(applyExecuteMessage(ex, { type: 'cancelled' }), 'ignored');
  assert.ok(runLine(ex).startsWith('cancelled: a new plan') && !runLine(ex).includes('…'), runLine(ex));
  ex.why = null;
  assert.equal(runLine(ex), 'cancelled: the arm stopped where it was', 'an ended run reads as ended');
  ex.status = 'failed';
  ex.why = 'the server is gone';
  assert.equal(runLine(ex), 'failed: the server is gone');
  assert.equal(runLine(null), '');
});
