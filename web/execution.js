// Executions on the page, as plain functions: an execution run and the server's messages applied
// to it, its replay, an action report's badge, a term's verdict, where a sim frame puts the
// objects, the executed scene to accept, the settings the page may send, and the capsule math the
// 3D view draws the arm with. No DOM, no three.js: node tests cover it.

/** What each outcome of an action report is called on its badge. */
export const OUTCOME_LABELS = {
  placed: 'placed',
  pick_failed: 'pick failed',
  dropped: 'dropped',
  unreachable: 'unreachable',
  timeout: 'timed out',
};

/** The speeds the server paces an execution to (simulated seconds per wall second). */
export const SPEEDS = [0.25, 0.5, 1, 2, 4, 8];

/** An execution run of request `id` with the `settings` sent, before the server said anything,
 *  of the plan `plan` (its request `id`, `text` and `terms`): a run belongs to the plan it started
 *  from, and its verdicts are labelled with that plan's terms whatever is planned after.
 *  `index` is the frame scrubbed to (-1: the latest); `playing` whether its replay runs. */
export function newExecution(id, settings, plan) {
  return { id, settings, planId: plan.id, planText: plan.text, planTerms: plan.terms, status: 'running', why: null, actions: [], goal: null, frames: [], badges: [], rounds: [], result: null, terms: [], index: -1, playing: false, anchor: null };
}

/**
 * Applies one of the server's messages about execution `ex` to it and says what it was:
 * 'started' (its actions and goal are known), 'frame' (a sim frame came), 'action' (an action's
 * report), 'round' (a closed loop's round), 'done' (`ex.result` and `ex.terms` are set), 'cancelled',
 * or 'ignored'. The status is the caller's to set (`done`, `cancelled`).
 */
export function applyExecuteMessage(ex, msg) {
  // Once it ended on the page (a new plan cancelled it), nothing more of it is taken; nor a run
  // of another plan than its own.
  if (ex.status !== 'running' || (msg.plan_id !== undefined && msg.plan_id !== ex.planId)) return 'ignored';
  switch (msg.type) {
    case 'execute_started':
      Object.assign(ex, { actions: msg.actions, goal: msg.goal });
      return 'started';
    case 'sim_frame':
      ex.frames.push(msg);
      return 'frame';
    case 'action_done':
      ex.badges.push(msg.report);
      return 'action';
    case 'execution_round':
      ex.rounds.push(msg);
      return 'round';
    case 'executed':
      Object.assign(ex, { result: msg.execution, terms: msg.terms });
      return 'done';
    case 'cancelled':
      return 'cancelled';
    default:
      return 'ignored';
  }
}

/** The sim frame an execution shows: the one scrubbed to, else the latest; null without frames. */
export function shownFrame(ex) {
  if (!ex?.frames.length) return null;
  return ex.frames[ex.index < 0 ? ex.frames.length - 1 : Math.min(ex.index, ex.frames.length - 1)];
}

/** Play or pause an execution's replay; playing from the end (or the latest) starts again at the
 *  first frame. Returns whether it plays now. */
export function togglePlayback(ex) {
  if (!ex.playing && (ex.index < 0 || ex.index >= ex.frames.length - 1)) ex.index = 0;
  ex.playing = !ex.playing;
  ex.anchor = { index: Math.max(0, ex.index), atMs: null };
  return ex.playing;
}

/** At wall time `now` (ms), a playing execution replay shows the frame `fps` frames a second
 *  have reached since it started playing (the frames were taken `speed / 30` simulated seconds
 *  apart, so 30 a second replays the run at its own speed), skipping what the page had no time
 *  to draw; it stops at the last frame. Returns whether the frame shown changed. */
export function advancePlayback(ex, now, fps = 30) {
  if (!ex?.playing) return false;
  if (!ex.anchor || ex.anchor.atMs === null) ex.anchor = { index: Math.max(0, ex.index), atMs: now };
  const next = Math.min(ex.frames.length - 1, ex.anchor.index + Math.floor(((now - ex.anchor.atMs) * fps) / 1000));
  const moved = next !== ex.index;
  ex.index = next;
  if (ex.index >= ex.frames.length - 1) ex.playing = false;
  return moved || !ex.playing;
}

/** Why a run ended on the page when a new plan started while it ran. */
export const REPLACED_BY_PLAN = 'cancelled: a new plan was started, and a run belongs to the plan it started from (the arm stopped where it was)';

/** The Execute panel's line under the badges while there is no result: what the run is doing,
 *  or how it ended. */
export function runLine(ex) {
  if (!ex || ex.result) return '';
  if (ex.status === 'running') return `running plan "${ex.planText}"…`;
  if (ex.status === 'cancelled') return ex.why ?? 'cancelled: the arm stopped where it was';
  return `failed${ex.why ? `: ${ex.why}` : ''}`;
}

/** A sim frame's time line. */
export function simTimeLine(frame) {
  return `${frame.sim_s.toFixed(1)} s simulated`;
}

/** A closed loop's rounds in one line: each round's retried objects. */
export function roundsLine(rounds) {
  return rounds.map((r) => `round ${r.round} retries ${r.retries.join(', ')}`).join('; ');
}

/** The line and badge of one term judged on the executed scene; `label` names the term. */
export function termVerdict(term, label) {
  const broken = term.off_table.length ? `broken: ${term.off_table.join(', ')} off the table` : 'broken';
  return {
    line: `${label}: energy ${term.energy.toFixed(3)} (threshold ${term.threshold.toFixed(3)}) `,
    kind: term.holds ? 'ok' : 'bad',
    text: term.holds ? 'holds' : broken,
    title: term.held_on_plan ? 'it held on the plan' : 'it did not hold on the plan either',
  };
}

/** The badge of one action report: its outcome, whether it knocked other objects, and a title
 *  with the action's errors. */
export function badgeOf(report) {
  const knocked = (report.disturbed ?? []).map((d) => d.id);
  const kind = report.outcome in OUTCOME_LABELS ? report.outcome : 'unknown';
  let label = `${report.pick} ${OUTCOME_LABELS[kind] ?? report.outcome}`;
  if (knocked.length) label += ` · knocked ${knocked.join(', ')}`;
  const lines = [
    `action ${report.index + 1}${report.round > 1 ? ` (round ${report.round})` : ''}: ${report.pick} ${OUTCOME_LABELS[kind] ?? report.outcome}`,
  ];
  if (report.reason) lines.push(`why: ${report.reason}`);
  lines.push(`${(1000 * report.error_xy_m).toFixed(1)} mm from its target, yaw off ${report.error_yaw_deg.toFixed(1)}°, tilted ${report.tilt_deg.toFixed(1)}°`);
  for (const d of report.disturbed ?? []) lines.push(`moved ${d.id} by ${(1000 * d.moved_m).toFixed(1)} mm`);
  for (const c of report.collisions ?? []) lines.push(`the ${c.link} touched ${c.id}`);
  lines.push(`${report.sim_s.toFixed(1)} s simulated`);
  return { kind, knocked, label, title: lines.join('\n') };
}

/** The table-plane centres a sim frame gives the scene's objects (scene order); an object the
 *  frame lacks keeps its centre. */
export function frameCenters(frame, scene) {
  const byId = new Map((frame?.objects ?? []).map((o) => [o.id, o.position]));
  return scene.objects.map((o) => {
    const p = byId.get(o.id) ?? o.position;
    return [p[0], p[1]];
  });
}

/** The turn about world z of a rotation quaternion `[x, y, z, w]`, radians. */
export function yawOf([x, y, z, w]) {
  return Math.atan2(2 * (w * z + x * y), 1 - 2 * (y * y + z * z));
}

/** The scene the physics left: every object still on the table at its executed position and yaw
 *  (from the execution's own `scene`), the others gone; everything else about each object kept. */
export function executedScene(current, execution) {
  const rest = new Map((execution.scene?.objects ?? []).map((o) => [o.id, o]));
  return {
    ...current,
    objects: current.objects
      .filter((o) => rest.has(o.id))
      .map((o) => {
        const r = rest.get(o.id);
        return { ...o, position: [...r.position], yaw: r.yaw };
      }),
  };
}

/** The ids of objects that left the table in an execution. */
export function offTable(execution) {
  return (execution.final ?? []).filter((o) => !o.on_table).map((o) => o.id);
}

/** The `execute` request's settings from the page's controls, clamped to what the server takes. */
export function executeSettings({ loop, speed, doneIou, retryRounds }) {
  const clamp = (v, lo, hi, fallback) => (Number.isFinite(v) ? Math.min(hi, Math.max(lo, v)) : fallback);
  return {
    loop: loop === 'closed' ? 'closed' : 'open',
    speed: clamp(Number(speed), SPEEDS[0], SPEEDS[SPEEDS.length - 1], 1),
    done_iou: clamp(Number(doneIou), 0.1, 0.95, 0.5),
    max_retry_rounds: Math.round(clamp(Number(retryRounds), 0, 2, 2)),
  };
}

/** A one-line account of a finished execution. */
export function executionSummary(execution, terms) {
  const actions = execution.actions ?? [];
  const placed = actions.filter((a) => a.outcome === 'placed').length;
  const holding = terms.filter((t) => t.holds).length;
  const gone = offTable(execution);
  let text = `executed: ${placed}/${actions.length} actions placed`;
  if (execution.rounds > 1) text += ` in ${execution.rounds} rounds`;
  text += `, ${holding}/${terms.length} terms hold on the executed scene`;
  if (gone.length) text += `; off the table: ${gone.join(', ')}`;
  return `${text} (${execution.sim_s.toFixed(1)} s simulated)`;
}

/** How to draw a capsule from `a` to `b` with a cylinder whose axis is +y: its centre, its length,
 *  and the rotation `[x, y, z, w]` that takes +y onto `b − a`. */
export function capsuleTransform(a, b) {
  const d = [b[0] - a[0], b[1] - a[1], b[2] - a[2]];
  const length = Math.hypot(d[0], d[1], d[2]);
  const center = [(a[0] + b[0]) / 2, (a[1] + b[1]) / 2, (a[2] + b[2]) / 2];
  if (length < 1e-12) return { center, length: 0, quaternion: [0, 0, 0, 1] };
  const u = d.map((v) => v / length);
  // q = (y × u, 1 + y·u), normalised; straight down turns half about x.
  const q = [u[2], 0, -u[0], 1 + u[1]];
  const norm = Math.hypot(...q);
  const quaternion = norm < 1e-9 ? [1, 0, 0, 0] : q.map((v) => v / norm);
  return { center, length, quaternion };
}

/** The four world points where a camera's image corners meet the plane z = `planeZ` (the
 *  frustum the 3D view draws), from a docs/formats.md camera file. */
export function frustumCorners(camera, planeZ = 0) {
  const m = camera.camera_to_world;
  const origin = [m[0][3], m[1][3], m[2][3]];
  return [[0, 0], [camera.width, 0], [camera.width, camera.height], [0, camera.height]].map(([u, v]) => {
    const ray = [(u - camera.cx) / camera.fx, (v - camera.cy) / camera.fy, 1];
    const dir = [0, 1, 2].map((i) => m[i][0] * ray[0] + m[i][1] * ray[1] + m[i][2] * ray[2]);
    const t = Math.abs(dir[2]) < 1e-9 ? 1 : (planeZ - origin[2]) / dir[2];
    return [0, 1, 2].map((i) => origin[i] + Math.max(0, t) * dir[i]);
  });
}
