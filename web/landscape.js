// The energy landscape as pixels and arrows: colour scaling of the grid, descent arrows from its
// gradient, the caption, which objects and terms the panel offers, and the one request in flight.
// Pure functions over the server's `landscape` reply and the plan's terms.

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

/** The ids a plan moves: its movable objects, then every term's subjects and members. */
export function moverIds(movable, terms) {
  const movers = new Set(movable ?? []);
  for (const t of terms) for (const id of [...(t.subjects ?? []), ...(t.members ?? [])]) movers.add(id);
  return movers;
}

/** The object select's options (every object, a mover marked •) and its value: the person's
 *  `picked` object for the goal shown while it still exists, else the goal's first mover, else the
 *  first object; `byDefault` says the value is the first mover, not the person's pick. */
export function objectChoice(objects, movers, picked) {
  const options = objects.map((o) => ({ value: o.id, text: `${o.id} ${o.color} ${o.category}${movers.has(o.id) ? ' •' : ''}` }));
  const ids = objects.map((o) => o.id);
  if (picked && ids.includes(picked)) return { options, value: picked, byDefault: false };
  const first = [...movers].find((id) => ids.includes(id));
  return { options, value: first ?? ids[0] ?? '', byDefault: first !== undefined };
}

/** The person's pick of the landscape's object, kept for one goal: `goal` names the goal shown (a
 *  plan, or the instruction's text while no plan is), and a pick made for another goal is gone. */
export function pickFor(pick, goal) {
  return pick && pick.goal === goal ? pick.id : null;
}

/** The term select's options ('' the total, else a term's index with its label) and its value:
 *  the `previous` one while it still exists, else the total. */
export function termChoice(labels, previous) {
  const options = [{ value: '', text: 'total' }, ...labels.map((text, i) => ({ value: String(i), text }))];
  return { options, value: options.some((o) => o.value === previous) ? previous : '' };
}

/** The line under the scale of a `landscape` reply: object, term and iteration; `why` (e.g. "the
 *  first object the plan moves") says why that object is shown when the page chose it. */
export function landscapeCaption(msg, why = null) {
  const object = why ? `${msg.object} (${why})` : msg.object;
  return `${object}, ${msg.term === null ? 'total' : `term ${msg.term}`}${msg.step !== null ? `, iteration ${msg.step}` : ''} (log scale)`;
}
