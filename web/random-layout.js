// Random table layouts for teaching: a few non-overlapping boxes of random colours and categories
// inside the workspace, drawn from a seeded generator. Pure functions.

/** The Ravens/CLIPort table (docs/formats.md's world frame), metres. */
export const WORKSPACE = { x: [0.25, 0.75], y: [-0.5, 0.5] };

const COLORS = ['red', 'green', 'blue', 'yellow', 'orange', 'purple', 'pink', 'brown', 'gray', 'cyan', 'white'];

// Footprint side range [min, max] and height (metres) per category.
const CATEGORIES = {
  cube: { side: [0.04, 0.06], height: 0.04 },
  block: { side: [0.04, 0.07], height: 0.04 },
  cylinder: { side: [0.04, 0.06], height: 0.06 },
  ring: { side: [0.05, 0.08], height: 0.02 },
  bowl: { side: [0.08, 0.12], height: 0.05 },
  plate: { side: [0.1, 0.14], height: 0.02 },
};

/** A seeded generator of uniform numbers in [0, 1) (mulberry32). */
export function mulberry32(seed) {
  let a = seed >>> 0;
  return () => {
    a = (a + 0x6d2b79f5) >>> 0;
    let t = a;
    t = Math.imul(t ^ (t >>> 15), t | 1);
    t ^= t + Math.imul(t ^ (t >>> 7), t | 61);
    return ((t ^ (t >>> 14)) >>> 0) / 4294967296;
  };
}

function pick(rng, items) {
  return items[Math.min(items.length - 1, Math.floor(rng() * items.length))];
}

function between(rng, lo, hi) {
  return lo + (hi - lo) * rng();
}

function apart(a, b, gap) {
  return (
    Math.abs(a.position[0] - b.position[0]) >= (a.size[0] + b.size[0]) / 2 + gap ||
    Math.abs(a.position[1] - b.position[1]) >= (a.size[1] + b.size[1]) / 2 + gap
  );
}

/** A version-1 scene of `count` boxes (ids o1, o2, ...) inside `workspace`, at least `gap` metres
 *  apart, with yaw 0. A box that finds no free place in `tries` draws is left out, so a crowded
 *  table can come back with fewer boxes. */
export function randomLayout(rng, { count = 4, workspace = WORKSPACE, gap = 0.01, tries = 200 } = {}) {
  const objects = [];
  const categories = Object.keys(CATEGORIES);
  for (let k = 0; k < count; k++) {
    const category = pick(rng, categories);
    const { side, height } = CATEGORIES[category];
    const round = category !== 'cube' && category !== 'block';
    const sx = between(rng, side[0], side[1]);
    const sy = round ? sx : between(rng, side[0], side[1]);
    const object = { id: `o${objects.length + 1}`, category, color: pick(rng, COLORS), size: [sx, sy, height], position: [0, 0, height / 2], yaw: 0 };
    for (let t = 0; t < tries; t++) {
      object.position[0] = between(rng, workspace.x[0] + sx / 2, workspace.x[1] - sx / 2);
      object.position[1] = between(rng, workspace.y[0] + sy / 2, workspace.y[1] - sy / 2);
      if (objects.every((o) => apart(o, object, gap))) {
        objects.push(object);
        break;
      }
    }
  }
  return { version: 1, workspace: { x: [...workspace.x], y: [...workspace.y] }, objects };
}
