// Energy curves over the iterations: one series per term and one for the total, scaled to a
// canvas; `drawCurves` paints them. A plan's curves are a `CurveTrace`: as many points as the
// canvas has pixel columns, however long the run, so adding a frame and drawing cost the same at
// step 10 and at step 2000.

export const SERIES_COLORS = ['#e4572e', '#17bebb', '#ffc914', '#76b041', '#a06cd5', '#f28482', '#3d5a80', '#ff7f11'];

/** Series [{label, values}] from frames: each term's energy, then the total. */
export function seriesOf(frames, labels) {
  const series = labels.map((label, i) => ({ label, values: frames.map((f) => f.term_energies[i]) }));
  series.push({ label: 'total', values: frames.map((f) => f.total) });
  return series;
}

/** [min, max] over every finite value (a flat or empty range is widened). */
export function valueRange(series) {
  let lo = Infinity;
  let hi = -Infinity;
  for (const s of series) {
    for (const v of s.values) {
      if (Number.isFinite(v)) {
        lo = Math.min(lo, v);
        hi = Math.max(hi, v);
      }
    }
  }
  if (!Number.isFinite(lo)) return [0, 1];
  if (hi - lo < 1e-9) return [lo - 0.5, hi + 0.5];
  return [lo, hi];
}

/** Polyline points [[px, py]] of `values` in a width × height box (y grows down); `nSteps` sets
 *  the x scale so a streaming series keeps its scale. */
export function polyline(values, range, width, height, nSteps = values.length, pad = 4) {
  const span = range[1] - range[0];
  const denominator = Math.max(1, nSteps - 1);
  return values.map((v, i) => [
    pad + ((width - 2 * pad) * i) / denominator,
    pad + (height - 2 * pad) * (1 - ((Number.isFinite(v) ? v : range[1]) - range[0]) / span),
  ]);
}

/** Paints the series and a cursor at iteration `cursor` on a 2D canvas. */
export function drawCurves(canvas, series, cursor, nSteps) {
  const ctx = canvas.getContext('2d');
  const { width, height } = canvas;
  paintGrid(ctx, width, height);
  if (series.length === 0 || series[0].values.length === 0) return;
  const range = valueRange(series);
  strokeSeries(ctx, series.map((s) => polyline(s.values, range, width, height, nSteps)));
  const cx = 4 + ((width - 8) * cursor) / Math.max(1, nSteps - 1);
  strokeCursor(ctx, cx, height);
  labelRange(ctx, range, height);
}

/** The curves' background and its three grid lines. */
function paintGrid(ctx, width, height) {
  ctx.clearRect(0, 0, width, height);
  ctx.fillStyle = '#1b1f27';
  ctx.fillRect(0, 0, width, height);
  ctx.strokeStyle = '#333a47';
  ctx.lineWidth = 1;
  for (let k = 1; k < 4; k++) {
    const y = (height * k) / 4;
    ctx.beginPath();
    ctx.moveTo(0, y);
    ctx.lineTo(width, y);
    ctx.stroke();
  }
}

/** Strokes one polyline per series in its colour; the last, the total, dashed white. */
function strokeSeries(ctx, lines) {
  lines.forEach((points, i) => {
    const isTotal = i === lines.length - 1;
    ctx.strokeStyle = isTotal ? '#ffffff' : SERIES_COLORS[i % SERIES_COLORS.length];
    ctx.lineWidth = isTotal ? 2 : 1.5;
    ctx.setLineDash(isTotal ? [5, 3] : []);
    ctx.beginPath();
    points.forEach(([x, y], k) => (k ? ctx.lineTo(x, y) : ctx.moveTo(x, y)));
    ctx.stroke();
  });
  ctx.setLineDash([]);
}

/** The red cursor at pixel column `cx`. */
function strokeCursor(ctx, cx, height) {
  ctx.strokeStyle = '#ff5555';
  ctx.lineWidth = 1;
  ctx.beginPath();
  ctx.moveTo(cx, 0);
  ctx.lineTo(cx, height);
  ctx.stroke();
}

/** The range's top and bottom values at the left edge. */
function labelRange(ctx, range, height) {
  ctx.fillStyle = '#aab';
  ctx.font = '10px sans-serif';
  ctx.fillText(range[1].toPrecision(3), 4, 11);
  ctx.fillText(range[0].toPrecision(3), 4, height - 3);
}

/**
 * A plan's energy curves kept at the canvas's resolution: per pixel column the last value of each
 * series that fell in it, and the range of every value added. `add` costs the number of series;
 * `polylines` the number of columns. `version` grows with every change, to redraw only then.
 */
export class CurveTrace {
  /** `width` pixels across (`pad` each side) for a run of `nSteps` iterations. */
  constructor(width, nSteps = 1, pad = 4) {
    this.width = width;
    this.pad = pad;
    this.version = 0;
    this.reset(0, nSteps);
  }

  /** Empties the trace for `nSeries` series over `nSteps` iterations. */
  reset(nSeries, nSteps) {
    this.nSeries = nSeries;
    this.nSteps = Math.max(1, nSteps);
    this.columns = new Map();
    this.lo = Infinity;
    this.hi = -Infinity;
    this.count = 0;
    this.version += 1;
  }

  /** The x pixel of iteration `step`. */
  x(step) {
    return this.pad + ((this.width - 2 * this.pad) * step) / Math.max(1, this.nSteps - 1);
  }

  /** Adds iteration `step`'s values (one per series; non-finite ones are drawn at the top). */
  add(step, values) {
    const column = Math.round(this.x(step));
    this.columns.set(column, values.slice(0, this.nSeries));
    for (const v of values) {
      if (Number.isFinite(v)) {
        this.lo = Math.min(this.lo, v);
        this.hi = Math.max(this.hi, v);
      }
    }
    this.count += 1;
    this.version += 1;
  }

  /** [min, max] of every finite value added (a flat or empty range widened as `valueRange`). */
  get range() {
    if (!Number.isFinite(this.lo)) return [0, 1];
    if (this.hi - this.lo < 1e-9) return [this.lo - 0.5, this.hi + 0.5];
    return [this.lo, this.hi];
  }

  /** Per series the points [[px, py]] in a `height`-pixel box, left to right. */
  polylines(height) {
    const [lo, hi] = this.range;
    const columns = [...this.columns.keys()].sort((a, b) => a - b);
    const y = (v) => this.pad + (height - 2 * this.pad) * (1 - ((Number.isFinite(v) ? v : hi) - lo) / (hi - lo));
    return Array.from({ length: this.nSeries }, (_, i) => columns.map((c) => [c, y(this.columns.get(c)[i])]));
  }
}

/** Paints a trace's curves (the last series, the total, dashed white) on a 2D context of
 *  `width` × `height`, with the grid and the range's labels; no cursor. */
export function drawTrace(ctx, trace, width, height) {
  paintGrid(ctx, width, height);
  if (trace.count === 0) return;
  strokeSeries(ctx, trace.polylines(height));
  labelRange(ctx, trace.range, height);
}

/** Paints the red cursor at iteration `step` of `trace` on a 2D context `height` pixels high. */
export function drawCursor(ctx, trace, step, height) {
  strokeCursor(ctx, trace.x(step), height);
}
