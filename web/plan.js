// A plan run as the page holds it, as plain functions: the settings the page sends, a new run,
// each of the server's plan messages applied to the run and its replay, and what the Plan panel
// and the table show of it (the end or the goal, the step label, the moved line). No DOM: node
// tests cover it.

/** The sampler settings the Plan panel has a field for (`set-FIELD`), in the order shown. */
export const SETTINGS_FIELDS = ['steps', 'chains', 'noise', 'step_size', 'seed'];

const WHOLE_FIELDS = ['steps', 'chains', 'seed'];

/** The `plan` request's settings from the fields' values (strings or numbers, by field name):
 *  every field a number, the counts and the seed rounded to whole numbers. */
export function settingsOf(values) {
  const settings = {};
  for (const f of SETTINGS_FIELDS) {
    const v = Number(values[f]);
    settings[f] = WHOLE_FIELDS.includes(f) ? Math.round(v) : v;
  }
  return settings;
}

/** Why a request about `text` on the tab's scene may not go now, or null when it may: no text, or
 *  an example is being edited (then `editingMessage`). */
export function askRefusal(text, editing, editingMessage) {
  if (!text) return 'type an instruction first';
  if (editing) return editingMessage;
  return null;
}

/** A plan run of request `id`, before the server said anything of it. `result` becomes the
 *  server's Plan once done; until the winning chain's frames arrive, live frames show the leading
 *  chain. `startCenters` are the objects' centres when it started (the table's ghosts). */
export function newPlan(id, text, settings, startCenters) {
  return { id, text, settings, terms: [], movable: [], startCenters, result: null, chosen: 0, nLive: 0, liveRound: null, live: null, gotFrames: false };
}

/**
 * Applies one of the server's messages about `plan` to it and to its `replay` (a `Replay`), and
 * says what it was: 'started' (its terms and movable objects are known), 'frame' (the replay
 * grew), 'done' (`plan.result` is set, the replay plays from the start), 'cancelled', or 'ignored'
 * (a live frame after the winning chain's frames, or a message of another type).
 */
export function applyPlanMessage(plan, replay, msg) {
  switch (msg.type) {
    case 'plan_started':
      plan.terms = msg.terms;
      plan.movable = msg.movable;
      return 'started';
    case 'live_frame':
      // While the sampler runs: the leading chain of the current batch, a few dozen times a second.
      if (plan.gotFrames) return 'ignored';
      if (msg.round !== plan.liveRound) {
        replay.reset();
        plan.liveRound = msg.round;
      }
      plan.live = msg;
      plan.nLive += 1;
      replay.append([msg.frame]);
      return 'frame';
    case 'frames':
      // The sampler is done: the winning chain's every step replaces the live view.
      if (!plan.gotFrames) {
        plan.gotFrames = true;
        replay.reset();
      }
      replay.append(msg.frames);
      return 'frame';
    case 'plan_done':
      plan.result = msg.plan;
      plan.chosen = msg.plan.best_chain;
      replay.finish(true);
      return 'done';
    case 'cancelled':
      return 'cancelled';
    default:
      return 'ignored';
  }
}

/** The status line of a `plan_done` message. */
export function doneLine(msg) {
  const ok = msg.plan.terms.filter((t) => t.satisfied).length;
  return `plan done: ${msg.n_frames} frames, ${ok}/${msg.plan.terms.length} terms satisfied, moved ${msg.plan.moved.join(', ') || 'nothing'}`;
}

/** Whether the table shows where the plan ends: the replay at its end (or no frames) once the
 *  plan is done. Then the ★ chain shows the plan's settled goal, another chain its raw end. */
export function showingEnd(plan, replay) {
  return Boolean(plan?.result) && (replay.length === 0 || (replay.atEnd && !replay.live));
}

/** Whether the table shows the plan's goal (`plan.goal`, what Accept applies). */
export function showingGoal(plan, replay) {
  return showingEnd(plan, replay) && plan.chosen === plan.result.best_chain;
}

/** The Plan panel's step label: the live frame's round, step and chain while the sampler runs,
 *  else the replay's step; marked when it shows the goal or a chain's end. */
export function stepLabel(plan, replay) {
  const frame = replay.current;
  const live = plan && !plan.gotFrames && plan.live;
  let label = '–';
  if (live) label = `live: round ${live.round + 1}, step ${live.frame.step} / ${live.n_steps - 1}, chain ${live.chain}`;
  else if (replay.length) label = `step ${frame?.step ?? replay.index} / ${replay.length - 1}`;
  if (showingGoal(plan, replay)) label += ' · goal (settled)';
  else if (showingEnd(plan, replay)) label += ` · chain ${plan.chosen}'s end`;
  return label;
}

/** How many iterations the energy curves span: the replay's, or what the run will have. */
export function curveSteps(plan, replay) {
  if (!plan) return 1;
  const live = !plan.gotFrames && plan.live;
  return Math.max(replay.length, live ? live.n_steps : (plan.settings?.steps ?? 0));
}

/** The line above a done plan's actions: what moved and how many pick-and-place actions. */
export function movedLine(result) {
  if (!result) return '';
  const n = result.actions.length;
  return `moved: ${result.moved.join(', ') || 'nothing'}${n ? `; ${n} pick-and-place action${n === 1 ? '' : 's'}:` : ''}`;
}

/** A legend badge of one of the core's verdicts (true, false, or null without a threshold). */
export function verdictBadge(verdict) {
  if (verdict === true) return { kind: 'ok', text: 'satisfied' };
  if (verdict === false) return { kind: 'bad', text: 'violated' };
  return { kind: 'unknown', text: 'no threshold' };
}

/** A chain thumbnail's caption: ★ on the best chain, and the chain's total energy. */
export function chainCaption(chain, k, bestChain) {
  return `${k === bestChain ? '★ ' : ''}chain ${k} · E ${chain.total.toFixed(2)}`;
}
