// The plan replay: which iteration is shown, play / pause / step / scrub; the core's verdicts as
// badges, the plan's goal and its actions as the page shows them.

export class Replay {
  constructor() {
    this.frames = [];
    this.index = 0;
    this.playing = false;
    this.live = false;
  }

  /** Starts a new plan's replay, following frames as they stream in. */
  reset() {
    this.frames = [];
    this.index = 0;
    this.playing = false;
    this.live = true;
  }

  /** Adds streamed frames; while live, the view follows the newest. */
  append(frames) {
    this.frames.push(...frames);
    if (this.live) this.index = this.frames.length - 1;
  }

  /** The stream ended; replays from the first frame if `autoplay`. */
  finish(autoplay = true) {
    this.live = false;
    if (autoplay && this.frames.length > 1) {
      this.index = 0;
      this.playing = true;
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

  /** Play or pause; playing from the end starts again from the first frame. */
  toggle() {
    if (this.playing) {
      this.playing = false;
    } else if (this.frames.length > 1) {
      this.live = false;
      if (this.atEnd) this.index = 0;
      this.playing = true;
    }
    return this.playing;
  }

  /** Advances a playing replay by `n` frames; stops at the end. Returns whether it moved. */
  tick(n = 1) {
    if (!this.playing) return false;
    const next = Math.min(this.frames.length - 1, this.index + n);
    const moved = next !== this.index;
    this.index = next;
    if (this.atEnd) this.playing = false;
    return moved;
  }
}

/** Frames per animation tick so a replay of `nFrames` takes about `seconds` at `fps`. */
export function framesPerTick(nFrames, seconds = 2, fps = 60) {
  return Math.max(1, Math.ceil(nFrames / (seconds * fps)));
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
