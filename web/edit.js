// Scene edits as pure functions: each returns a new scene and leaves the old one as it was
// (so undo and redo can keep every version). Positions stay inside the workspace.

import { footprint } from './view.js';

const MIN_SIZE_M = 0.01;

function clone(scene) {
  return JSON.parse(JSON.stringify(scene));
}

function clampCenter(scene, object, center) {
  const box = footprint(object, [0, 0]);
  const hx = box.maxs[0];
  const hy = box.maxs[1];
  const ws = scene.workspace;
  const clamp = (v, lo, hi) => (lo > hi ? (lo + hi) / 2 : Math.min(hi, Math.max(lo, v)));
  return [clamp(center[0], ws.x[0] + hx, ws.x[1] - hx), clamp(center[1], ws.y[0] + hy, ws.y[1] - hy)];
}

/** The scene with object `id` centred at `center` (clamped so its footprint stays on the table). */
export function moveObject(scene, id, center) {
  const next = clone(scene);
  const object = next.objects.find((o) => o.id === id);
  if (!object) return next;
  const [x, y] = clampCenter(next, object, center);
  object.position[0] = x;
  object.position[1] = y;
  return next;
}

/** The scene with object `id` given footprint extents `sizeXY` (metres), clamped to the table. */
export function resizeObject(scene, id, sizeXY) {
  const next = clone(scene);
  const object = next.objects.find((o) => o.id === id);
  if (!object) return next;
  const ws = next.workspace;
  object.size[0] = Math.min(ws.x[1] - ws.x[0], Math.max(MIN_SIZE_M, sizeXY[0]));
  object.size[1] = Math.min(ws.y[1] - ws.y[0], Math.max(MIN_SIZE_M, sizeXY[1]));
  const [x, y] = clampCenter(next, object, [object.position[0], object.position[1]]);
  object.position[0] = x;
  object.position[1] = y;
  return next;
}

/** An id not yet in the scene: o1, o2, ... */
export function nextId(scene) {
  const taken = new Set(scene.objects.map((o) => o.id));
  for (let n = scene.objects.length + 1; ; n++) {
    if (!taken.has(`o${n}`)) return `o${n}`;
  }
}

function overlapsAny(scene, object, center) {
  const a = footprint(object, center);
  return scene.objects.some((o) => {
    const b = footprint(o);
    return a.mins[0] < b.maxs[0] && b.mins[0] < a.maxs[0] && a.mins[1] < b.maxs[1] && b.mins[1] < a.maxs[1];
  });
}

/** A free centre for `object` near `preferred`: the nearest point of a grid that overlaps nothing. */
export function freeSpot(scene, object, preferred) {
  const ws = scene.workspace;
  let best = null;
  let bestDistance = Infinity;
  const n = 24;
  for (let i = 0; i <= n; i++) {
    for (let j = 0; j <= n; j++) {
      const c = clampCenter(scene, object, [ws.x[0] + ((ws.x[1] - ws.x[0]) * i) / n, ws.y[0] + ((ws.y[1] - ws.y[0]) * j) / n]);
      if (overlapsAny(scene, object, c)) continue;
      const d = (c[0] - preferred[0]) ** 2 + (c[1] - preferred[1]) ** 2;
      if (d < bestDistance) {
        bestDistance = d;
        best = c;
      }
    }
  }
  return best ?? clampCenter(scene, object, preferred);
}

/** The scene with a new object; returns {scene, id}. */
export function addObject(scene, { category, color, size }, preferred = null) {
  const next = clone(scene);
  const id = nextId(next);
  const ws = next.workspace;
  const object = { id, category, color, size: [...size], position: [0, 0, size[2] / 2], yaw: 0 };
  const at = freeSpot(next, object, preferred ?? [(ws.x[0] + ws.x[1]) / 2, (ws.y[0] + ws.y[1]) / 2]);
  object.position[0] = at[0];
  object.position[1] = at[1];
  next.objects.push(object);
  return { scene: next, id };
}

/** The scene with a copy of object `id` beside it; returns {scene, id} (id null if absent). */
export function duplicateObject(scene, id) {
  const source = scene.objects.find((o) => o.id === id);
  if (!source) return { scene: clone(scene), id: null };
  const offset = [source.position[0] + source.size[0] * 1.2, source.position[1] + source.size[1] * 1.2];
  const { rgb } = source;
  const result = addObject(scene, { category: source.category, color: source.color, size: source.size }, offset);
  const copy = result.scene.objects.find((o) => o.id === result.id);
  copy.yaw = source.yaw || 0;
  if (rgb) copy.rgb = [...rgb];
  return result;
}

/** The scene without object `id`. */
export function deleteObject(scene, id) {
  const next = clone(scene);
  next.objects = next.objects.filter((o) => o.id !== id);
  return next;
}

/** The scene with every object's table-plane centre replaced (`centers` in object order). */
export function applyCenters(scene, centers) {
  const next = clone(scene);
  next.objects.forEach((o, i) => {
    if (centers[i]) {
      o.position[0] = centers[i][0];
      o.position[1] = centers[i][1];
    }
  });
  return next;
}

/** Table-plane centres of every object, in order. */
export function centersOf(scene) {
  return scene.objects.map((o) => [o.position[0], o.position[1]]);
}
