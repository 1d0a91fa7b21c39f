// The energy landscape as pixels and arrows: colour scaling of the grid, and descent arrows from
// its gradient. Pure functions over the server's `landscape` reply.

import { heatColor } from './colors.js';

/** Maps an energy to [0, 1] on a log scale over `range` (robust to a few huge values). */
export function normalize(e, range) {
  const span = range[1] - range[0];
  if (!(span > 0) || !Number.isFinite(e)) return Number.isFinite(e) ? 0 : 1;
  return Math.log1p((9 * (e - range[0])) / span) / Math.log(10);
}

/** RGBA pixels (n × n, row = world x, column = world y) of the landscape. */
export function heatmapPixels(landscape, alpha = 200) {
  const n = landscape.cells;
  const pixels = new Uint8ClampedArray(n * n * 4);
  for (let k = 0; k < n * n; k++) {
    const [r, g, b] = heatColor(normalize(landscape.energy[k], landscape.range));
    pixels.set([r, g, b, alpha], 4 * k);
  }
  return pixels;
}

/** Descent arrows: every `every`-th cell, from the cell centre toward −gradient, in world metres,
 *  longest `maxLength` for the steepest cell (lengths grow with the log of the slope). */
export function descentArrows(landscape, every = 4, maxLength = 0.04) {
  const n = landscape.cells;
  const cellX = (landscape.x_range[1] - landscape.x_range[0]) / n;
  const cellY = (landscape.y_range[1] - landscape.y_range[0]) / n;
  let steepest = 0;
  for (const g of landscape.grad) steepest = Math.max(steepest, Math.hypot(g[0], g[1]));
  const arrows = [];
  if (!(steepest > 0)) return arrows;
  const offset = Math.floor(every / 2);
  for (let row = offset; row < n; row += every) {
    for (let col = offset; col < n; col += every) {
      const g = landscape.grad[row * n + col];
      const magnitude = Math.hypot(g[0], g[1]);
      if (!(magnitude > 0)) continue;
      const length = (maxLength * Math.log1p((99 * magnitude) / steepest)) / Math.log(100);
      const from = [landscape.x_range[0] + (row + 0.5) * cellX, landscape.y_range[0] + (col + 0.5) * cellY];
      arrows.push({ from, to: [from[0] - (g[0] / magnitude) * length, from[1] - (g[1] / magnitude) * length] });
    }
  }
  return arrows;
}

/** World point of the lowest cell. */
export function lowestCell(landscape) {
  const n = landscape.cells;
  let best = 0;
  for (let k = 1; k < n * n; k++) if (landscape.energy[k] < landscape.energy[best]) best = k;
  const row = Math.floor(best / n);
  const col = best % n;
  return [
    landscape.x_range[0] + ((row + 0.5) * (landscape.x_range[1] - landscape.x_range[0])) / n,
    landscape.y_range[0] + ((col + 0.5) * (landscape.y_range[1] - landscape.y_range[0])) / n,
  ];
}

/**
 * Settles the landscape request `holder` has in flight (`holder.lsInFlight`) when `id` is its
 * reply, cancellation or error: whether it was; if so, a request that came meanwhile
 * (`holder.lsPending`) goes now through `request`.
 */
export function settleLandscape(holder, id, request) {
  // A reply without an id (an error about an unreadable message) answers no landscape.
  if (id == null || id !== holder.lsInFlight) return false;
  holder.lsInFlight = null;
  if (holder.lsPending) {
    holder.lsPending = false;
    request();
  }
  return true;
}
