// The plan replay: which iteration is shown, play / pause / step / scrub, and the per-term verdicts.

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

/** Each term's verdict at `energies`: true (satisfied), false (violated) or null (no threshold). */
export function verdicts(terms, energies) {
  return terms.map((term, i) => {
    const e = energies?.[i];
    if (typeof term.threshold !== 'number' || typeof e !== 'number') return null;
    return e < term.threshold;
  });
}

/** A term's label: concept(subjects, references) or concept(members). */
export function termLabel(term) {
  if (term.kind === 'shape') return `${term.concept}(${term.members.join(', ')})`;
  return `${term.concept}(${term.subjects.join(', ')} | ${term.references.join(', ')})`;
}
