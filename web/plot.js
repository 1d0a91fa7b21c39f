// Energy curves over the iterations: one series per term and one for the total, scaled to a
// canvas; `drawCurves` paints them.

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
  ctx.clearRect(0, 0, width, height);
  ctx.fillStyle = '#1b1f27';
  ctx.fillRect(0, 0, width, height);
  if (series.length === 0 || series[0].values.length === 0) return;
  const range = valueRange(series);
  ctx.strokeStyle = '#333a47';
  ctx.lineWidth = 1;
  for (let k = 1; k < 4; k++) {
    const y = (height * k) / 4;
    ctx.beginPath();
    ctx.moveTo(0, y);
    ctx.lineTo(width, y);
    ctx.stroke();
  }
  series.forEach((s, i) => {
    const isTotal = i === series.length - 1;
    ctx.strokeStyle = isTotal ? '#ffffff' : SERIES_COLORS[i % SERIES_COLORS.length];
    ctx.lineWidth = isTotal ? 2 : 1.5;
    ctx.setLineDash(isTotal ? [5, 3] : []);
    ctx.beginPath();
    polyline(s.values, range, width, height, nSteps).forEach(([x, y], k) => (k ? ctx.lineTo(x, y) : ctx.moveTo(x, y)));
    ctx.stroke();
  });
  ctx.setLineDash([]);
  const cx = 4 + ((width - 8) * cursor) / Math.max(1, nSteps - 1);
  ctx.strokeStyle = '#ff5555';
  ctx.lineWidth = 1;
  ctx.beginPath();
  ctx.moveTo(cx, 0);
  ctx.lineTo(cx, height);
  ctx.stroke();
  ctx.fillStyle = '#aab';
  ctx.font = '10px sans-serif';
  ctx.fillText(range[1].toPrecision(3), 4, 11);
  ctx.fillText(range[0].toPrecision(3), 4, height - 3);
}
