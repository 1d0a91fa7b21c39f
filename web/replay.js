// The plan replay: which iteration is shown, play / pause / step / scrub at the speed picked; the
// core's verdicts as badges, the plan's goal and its actions as the page shows them.

/** The replay speeds the page offers, in Langevin steps a wall second; `auto` plays any run in
 *  `AUTO_SECONDS`. */
export const REPLAY_SPEEDS = ['auto', 10, 25, 50, 100, 250, 500, 1000];
export const AUTO_SECONDS = 3;

/** A replay speed's label in the speed control. */
export function speedLabel(speed) {
  return speed === 'auto' ? `whole run in ${AUTO_SECONDS} s` : `${speed} steps/s`;
}

/**
 * The replay of a plan's frames: which one is shown, and play / pause / step / scrub. A playing
 * replay is driven by time, not by ticks: each `tick(now)` shows the frame the speed has reached
 * since it started playing (frames the page had no time to draw are skipped), so it plays at the
 * speed picked on any machine and never stops before its end while it says it plays.
 */
export class Replay {
  constructor() {
    this.frames = [];
    this.index = 0;
    this.playing = false;
    this.live = false;
    this.speed = 'auto';
    // Counts `reset`s, so a view of the frames knows when to start again.
    this.generation = 0;
    // Where and when playing started (`atMs` null until the first tick after).
    this.anchor = { index: 0, atMs: null };
  }

  /** Starts a new plan's replay, following frames as they stream in. */
  reset() {
    this.generation += 1;
    this.frames = [];
    this.index = 0;
    this.playing = false;
    this.live = true;
  }

  /** Adds streamed frames; while live, the view follows the newest. */
  append(frames) {
    for (const f of frames) this.frames.push(f);
    if (this.live) this.index = this.frames.length - 1;
  }

  /** The stream ended; replays from the first frame if `autoplay`. */
  finish(autoplay = true) {
    this.live = false;
    if (autoplay && this.frames.length > 1) {
      this.index = 0;
      this.start();
    }
  }

  get length() {
    return this.frames.length;
  }

  get current() {
    return this.frames[this.index] ?? null;
  }

  get atEnd() {
    return this.index >= this.frames.length - 1;
  }

  /** Steps a wall second at the speed picked. */
  get stepsPerSecond() {
    return this.speed === 'auto' ? Math.max(1, this.frames.length / AUTO_SECONDS) : this.speed;
  }

  /** Picks the speed (one of `REPLAY_SPEEDS`; anything else is `auto`); a playing replay goes
   *  on from where it is at the new speed. */
  setSpeed(speed) {
    const n = Number(speed);
    this.speed = REPLAY_SPEEDS.includes(n) ? n : 'auto';
    if (this.playing) this.start();
  }

  start() {
    this.playing = true;
    this.anchor = { index: this.index, atMs: null };
  }

  /** Shows iteration `k`, clamped; stops playing and following the stream. */
  seek(k) {
    this.live = false;
    this.playing = false;
    this.index = Math.max(0, Math.min(this.frames.length - 1, Math.round(k)));
    return this.index;
  }

  /** One iteration forward (+1) or back (-1). */
  step(delta) {
    return this.seek(this.index + delta);
  }

  /** Pauses a playing replay. */
  pause() {
    this.playing = false;
  }

  /** Play or pause; playing from the end starts again from the first frame. */
  toggle() {
    if (this.playing) {
      this.playing = false;
    } else if (this.frames.length > 1) {
      this.live = false;
      if (this.atEnd) this.index = 0;
      this.start();
    }
    return this.playing;
  }

  /** At wall time `nowMs`: a playing replay shows the frame its speed has reached, and stops at
   *  the last one. Returns whether the frame shown changed. */
  tick(nowMs) {
    if (!this.playing) return false;
    if (this.anchor.atMs === null) this.anchor.atMs = nowMs;
    const elapsedS = Math.max(0, nowMs - this.anchor.atMs) / 1000;
    const next = Math.min(this.frames.length - 1, this.anchor.index + Math.floor(elapsedS * this.stepsPerSecond));
    const moved = next !== this.index;
    this.index = next;
    if (this.atEnd) this.playing = false;
    return moved || !this.playing;
  }
}

/** The `nTerms` badges of a list of the core's verdicts (a frame's `satisfied`, or the plan's
 *  terms' `satisfied`): true, false, or null where there is none. The page never judges a term
 *  itself; the core's rule is the worst pair below the threshold. */
export function verdictsOf(nTerms, satisfied) {
  return Array.from({ length: nTerms }, (_, i) => (typeof satisfied?.[i] === 'boolean' ? satisfied[i] : null));
}

/** The centres of `scene`'s objects at the plan's goal (`plan.goal.objects`, matched by id); an
 *  object the goal does not list keeps its own. */
export function goalCenters(plan, scene) {
  const goal = new Map((plan?.goal?.objects ?? []).map((o) => [o.id, o.position]));
  return scene.objects.map((o) => {
    const p = goal.get(o.id) ?? o.position;
    return [p[0], p[1]];
  });
}

/** One line per action: "pick o1 → (x, y)", a temporary put-down marked as such. */
export function actionLines(plan) {
  return (plan?.actions ?? []).map((a, k) => {
    const [x, y] = a.place.position;
    const note = a.temporary ? ' (temporary put-down; it moves again later)' : '';
    return `${k + 1}. pick ${a.pick} → place at (${x.toFixed(3)}, ${y.toFixed(3)})${note}`;
  });
}

/** A term's label: concept(subjects, references) or concept(members). */
export function termLabel(term) {
  if (term.kind === 'shape') return `${term.concept}(${term.members.join(', ')})`;
  return `${term.concept}(${term.subjects.join(', ')} | ${term.references.join(', ')})`;
}
