import { test } from 'node:test';
import assert from 'node:assert/strict';
import { Replay } from '../replay.js';
import { SETTINGS_FIELDS, settingsOf, askRefusal, newPlan, applyPlanMessage, doneLine, showingEnd, showingGoal, stepLabel, curveSteps, movedLine, verdictBadge, chainCaption } from '../plan.js';

const frame = (step, x = 0.5) => ({ step, centers: [[x, 0]], term_energies: [1], satisfied: [false], total: 1 });
const result = (over = {}) => ({
  best_chain: 1,
  chains: [{ centers: [[0.3, 0.1]], total: 2.5 }, { centers: [[0.6, -0.2]], total: 0.125 }],
  goal: { objects: [{ id: 'a', position: [0.61, -0.21, 0.02] }] },
  terms: [{ satisfied: true, energy: 0.1 }, { satisfied: false, energy: 0.9 }],
  moved: ['a'],
  actions: [{ pick: 'a', place: { position: [0.61, -0.21, 0.02] }, temporary: false }],
  total: 0.125,
  ...over,
});

function runningPlan() {
  const plan = newPlan(7, 'put a left of b', { steps: 120 }, [[0.5, 0]]);
  const replay = new Replay();
  replay.reset();
  return { plan, replay };
}

test('settings: every field a number, the counts and the seed whole', () => {
  assert.deepEqual(settingsOf({ steps: '199.6', chains: '8.4', noise: '0.0125', step_size: '0.0005', seed: '41.5' }), { steps: 200, chains: 8, noise: 0.0125, step_size: 0.0005, seed: 42 });
  assert.deepEqual(Object.keys(settingsOf({})), SETTINGS_FIELDS);
  assert.ok(Number.isNaN(settingsOf({ steps: 'x' }).steps));
});

test('a request is refused without text, and while an example is open', () => {
  assert.equal(askRefusal('', false, 'busy'), 'type an instruction first');
  assert.equal(askRefusal('', true, 'busy'), 'type an instruction first');
  assert.equal(askRefusal('put a left of b', true, 'press Back'), 'press Back');
  assert.equal(askRefusal('put a left of b', false, 'press Back'), null);
});

test('live frames follow the newest round, and stop once the winning chain arrives', () => {
  const { plan, replay } = runningPlan();
  assert.equal(applyPlanMessage(plan, replay, { type: 'plan_started', terms: [{ concept: 'left' }], movable: ['a'] }), 'started');
  assert.deepEqual(plan.movable, ['a']);
  const live = (round, step) => ({ type: 'live_frame', round, chain: 2, n_steps: 120, frame: frame(step) });
  applyPlanMessage(plan, replay, live(0, 0));
  applyPlanMessage(plan, replay, live(0, 1));
  assert.equal(replay.length, 2);
  assert.equal(plan.nLive, 2);
  // A new round starts the live view again.
  assert.equal(applyPlanMessage(plan, replay, live(1, 0)), 'frame');
  assert.equal(replay.length, 1);
  assert.equal(plan.liveRound, 1);
  assert.equal(stepLabel(plan, replay), 'live: round 2, step 0 / 119, chain 2');
  // The winning chain's frames replace the live ones, once; later live frames are ignored.
  applyPlanMessage(plan, replay, { type: 'frames', frames: [frame(0), frame(1), frame(2)] });
  applyPlanMessage(plan, replay, { type: 'frames', frames: [frame(3)] });
  assert.equal(replay.length, 4);
  assert.equal(applyPlanMessage(plan, replay, live(1, 5)), 'ignored');
  assert.equal(replay.length, 4);
  assert.equal(plan.nLive, 3);
  assert.equal(stepLabel(plan, replay), 'step 3 / 3');
});

test('done: the best chain is chosen and the replay plays from the start', () => {
  const { plan, replay } = runningPlan();
  replay.append([frame(0), frame(1), frame(2)]);
  assert.equal(applyPlanMessage(plan, replay, { type: 'plan_done', plan: result(), n_frames: 3 }), 'done');
  assert.equal(plan.chosen, 1);
  assert.ok(replay.playing && replay.index === 0);
  assert.ok(!showingEnd(plan, replay), 'not while the replay plays');
  replay.seek(2);
  assert.ok(showingEnd(plan, replay) && showingGoal(plan, replay));
  assert.equal(stepLabel(plan, replay), 'step 2 / 2 · goal (settled)');
  plan.chosen = 0;
  assert.ok(showingEnd(plan, replay) && !showingGoal(plan, replay));
  assert.equal(stepLabel(plan, replay), "step 2 / 2 · chain 0's end");
  replay.seek(1);
  assert.ok(!showingEnd(plan, replay));
  assert.equal(applyPlanMessage(plan, replay, { type: 'cancelled' }), 'cancelled');
  assert.equal(applyPlanMessage(plan, replay, { type: 'unheard_of' }), 'ignored');
});

test('a done plan without frames shows its end at once; no plan shows nothing', () => {
  const plan = { ...newPlan(1, 't', {}, []), result: result(), chosen: 1 };
  const replay = new Replay();
  assert.ok(showingGoal(plan, replay));
  assert.equal(stepLabel(plan, replay), '– · goal (settled)');
  assert.ok(!showingEnd(null, replay));
  assert.equal(stepLabel(null, replay), '–');
});

test('the curves span the replay, the live run or the settings', () => {
  const { plan, replay } = runningPlan();
  assert.equal(curveSteps(null, replay), 1);
  assert.equal(curveSteps(plan, replay), 120);
  plan.live = { n_steps: 300 };
  assert.equal(curveSteps(plan, replay), 300);
  plan.gotFrames = true;
  replay.append(Array.from({ length: 150 }, (_, k) => frame(k)));
  assert.equal(curveSteps(plan, replay), 150);
});

test('lines: done status, moved, chain captions and verdict badges', () => {
  assert.equal(doneLine({ plan: result(), n_frames: 12 }), 'plan done: 12 frames, 1/2 terms satisfied, moved a');
  assert.equal(doneLine({ plan: result({ moved: [] }), n_frames: 0 }), 'plan done: 0 frames, 1/2 terms satisfied, moved nothing');
  assert.equal(movedLine(null), '');
  assert.equal(movedLine(result()), 'moved: a; 1 pick-and-place action:');
  assert.equal(movedLine(result({ moved: ['a', 'b'], actions: [{}, {}] })), 'moved: a, b; 2 pick-and-place actions:');
  assert.equal(movedLine(result({ moved: [], actions: [] })), 'moved: nothing');
  assert.equal(chainCaption({ total: 0.125 }, 1, 1), '★ chain 1 · E 0.13');
  assert.equal(chainCaption({ total: 2.5 }, 0, 1), 'chain 0 · E 2.50');
  assert.deepEqual(verdictBadge(true), { kind: 'ok', text: 'satisfied' });
  assert.deepEqual(verdictBadge(false), { kind: 'bad', text: 'violated' });
  assert.deepEqual(verdictBadge(null), { kind: 'unknown', text: 'no threshold' });
});
