import { test } from 'node:test';
import assert from 'node:assert/strict';
import { normalize, heatmapPixels, descentArrows, lowestCell, settleLandscape, moverIds, objectChoice, pickFor, termChoice, landscapeCaption } from '../landscape.js';
import { colorOf, heatColor, textColorOn } from '../colors.js';
import { seriesOf, valueRange, polyline } from '../plot.js';

function bowl(n) {
  // E = (x - 0.5)^2 + (y - 0.2)^2 on the default workspace.
  const x_range = [0.25, 0.75];
  const y_range = [-0.5, 0.5];
  const energy = [];
  const grad = [];
  for (let r = 0; r < n; r++) {
    for (let c = 0; c < n; c++) {
      const x = x_range[0] + ((r + 0.5) * 0.5) / n;
      const y = y_range[0] + ((c + 0.5) * 1.0) / n;
      energy.push((x - 0.5) ** 2 + (y - 0.2) ** 2);
      grad.push([2 * (x - 0.5), 2 * (y - 0.2)]);
    }
  }
  const range = [Math.min(...energy), Math.max(...energy)];
  return { cells: n, x_range, y_range, energy, grad, range };
}

test('normalize maps the range onto [0, 1], monotonically', () => {
  const range = [2, 12];
  assert.equal(normalize(2, range), 0);
  assert.ok(Math.abs(normalize(12, range) - 1) < 1e-12);
  assert.ok(normalize(3, range) < normalize(4, range));
  assert.equal(normalize(5, [5, 5]), 0);
  assert.equal(normalize(NaN, range), 1);
});

test('heatmap pixels: one RGBA per cell, dark where the energy is low', () => {
  const l = bowl(16);
  const px = heatmapPixels(l);
  assert.equal(px.length, 16 * 16 * 4);
  const k = l.energy.indexOf(l.range[0]);
  const j = l.energy.indexOf(l.range[1]);
  const brightness = (i) => px[4 * i] + px[4 * i + 1] + px[4 * i + 2];
  assert.ok(brightness(k) < brightness(j));
});

test('arrows point downhill, toward the minimum', () => {
  const l = bowl(32);
  const arrows = descentArrows(l, 4, 0.04);
  assert.equal(arrows.length, 64);
  const min = lowestCell(l);
  assert.ok(Math.abs(min[0] - 0.5) < 0.02 && Math.abs(min[1] - 0.2) < 0.04);
  for (const a of arrows) {
    const before = Math.hypot(a.from[0] - 0.5, a.from[1] - 0.2);
    const after = Math.hypot(a.to[0] - 0.5, a.to[1] - 0.2);
    assert.ok(after <= before + 1e-12, 'each arrow goes toward the minimum');
    assert.ok(Math.hypot(a.to[0] - a.from[0], a.to[1] - a.from[1]) <= 0.04 + 1e-12);
  }
  assert.deepEqual(descentArrows({ ...l, grad: l.grad.map(() => [0, 0]) }), []);
});

test('colours: words, rgb, light/dark, unknown words are stable', () => {
  assert.deepEqual(colorOf({ color: 'red' }), [220, 50, 47]);
  assert.deepEqual(colorOf({ color: 'whatever', rgb: [1, 2, 3] }), [1, 2, 3]);
  const light = colorOf({ color: 'light blue' });
  const blue = colorOf({ color: 'blue' });
  assert.ok(light.every((c, i) => c >= blue[i]));
  assert.deepEqual(colorOf({ color: 'chartreuse' }), colorOf({ color: 'chartreuse' }));
  assert.equal(textColorOn([250, 250, 250]), '#111');
  assert.equal(textColorOn([10, 10, 10]), '#fff');
  assert.deepEqual(heatColor(0), [68, 1, 84]);
  assert.deepEqual(heatColor(1), [253, 231, 37]);
  assert.deepEqual(heatColor(2), heatColor(1));
});

test('curves: a series per term plus the total, scaled into the box', () => {
  const frames = [0, 1, 2].map((s) => ({ step: s, term_energies: [3 - s, 1], total: 4 - s }));
  const series = seriesOf(frames, ['left', 'behind']);
  assert.deepEqual(series.map((s) => s.label), ['left', 'behind', 'total']);
  assert.deepEqual(series[2].values, [4, 3, 2]);
  const range = valueRange(series);
  assert.deepEqual(range, [1, 4]);
  const pts = polyline(series[2].values, range, 100, 50, 3, 0);
  assert.deepEqual(pts, [[0, 0], [50, 50 / 3], [100, 100 / 3]]);
  assert.deepEqual(valueRange([{ values: [2, 2] }]), [1.5, 2.5]);
  assert.deepEqual(valueRange([]), [0, 1]);
});

test('a settled landscape sends the request that waited, once', () => {
  const holder = { lsInFlight: 4, lsPending: true };
  let sent = 0;
  assert.equal(settleLandscape(holder, 3, () => sent++), false);
  assert.deepEqual([holder.lsInFlight, holder.lsPending, sent], [4, true, 0]);
  assert.equal(settleLandscape(holder, 4, () => sent++), true);
  assert.deepEqual([holder.lsInFlight, holder.lsPending, sent], [null, false, 1]);
});

test('a reply without an id settles no landscape, even when none is in flight', () => {
  const idle = { lsInFlight: null, lsPending: false };
  assert.equal(settleLandscape(idle, null, () => {}), false);
  assert.equal(settleLandscape(idle, undefined, () => {}), false);
  const busy = { lsInFlight: 7, lsPending: false };
  assert.equal(settleLandscape(busy, null, () => {}), false);
  assert.equal(busy.lsInFlight, 7);
});

test('the movers: the plan\'s movable objects, then the terms\' subjects and members', () => {
  const terms = [{ subjects: ['b'], references: ['c'] }, { members: ['d', 'a'] }];
  assert.deepEqual([...moverIds(['a'], terms)], ['a', 'b', 'd']);
  assert.deepEqual([...moverIds(undefined, [])], []);
});

test("the object select: the person's pick while it exists, else the first mover, else the first object", () => {
  const objects = [{ id: 'a', color: 'red', category: 'cube' }, { id: 'b', color: 'blue', category: 'bowl' }];
  const movers = new Set(['b']);
  const { options, value, byDefault } = objectChoice(objects, movers, 'a');
  assert.deepEqual(options, [{ value: 'a', text: 'a red cube' }, { value: 'b', text: 'b blue bowl •' }]);
  assert.equal(value, 'a');
  assert.equal(byDefault, false);
  assert.deepEqual([objectChoice(objects, movers, 'gone').value, objectChoice(objects, movers, 'gone').byDefault], ['b', true]);
  assert.equal(objectChoice(objects, movers, null).value, 'b');
  assert.deepEqual([objectChoice(objects, new Set(), null).value, objectChoice(objects, new Set(), null).byDefault], ['a', false]);
  // A mover the scene no longer has is passed over.
  assert.equal(objectChoice(objects, new Set(['gone', 'b']), null).value, 'b');
  assert.equal(objectChoice([], new Set(), 'a').value, '');
});

test("a pick holds for the goal it was made for: a new plan (another object) or another instruction drops it", () => {
  const planA = { id: 1 };
  const planB = { id: 2 };
  const pick = { goal: planA, id: 'o3' };
  assert.equal(pickFor(pick, planA), 'o3');
  assert.equal(pickFor(pick, planB), null);
  assert.equal(pickFor(pick, 'put the red cube left of the blue bowl'), null);
  assert.equal(pickFor({ goal: 'put a left of b', id: 'o1' }, 'put a left of b'), 'o1');
  assert.equal(pickFor(null, planA), null);
});

test('the term select: the total, then each term; a gone term falls back to the total', () => {
  const { options, value } = termChoice(['left(a | b)', 'cluster(c, d)'], '1');
  assert.deepEqual(options, [{ value: '', text: 'total' }, { value: '0', text: 'left(a | b)' }, { value: '1', text: 'cluster(c, d)' }]);
  assert.equal(value, '1');
  assert.equal(termChoice(['left(a | b)'], '1').value, '');
});

test('the caption names the object, the term and the iteration', () => {
  assert.equal(landscapeCaption({ object: 'a', term: null, step: null }), 'a, total (log scale)');
  assert.equal(landscapeCaption({ object: 'a', term: 1, step: 40 }), 'a, term 1, iteration 40 (log scale)');
  assert.equal(landscapeCaption({ object: 'b', term: 0, step: 0 }), 'b, term 0, iteration 0 (log scale)');
  assert.equal(landscapeCaption({ object: 'o2', term: null, step: 3 }, 'the first object the plan moves'), 'o2 (the first object the plan moves), total, iteration 3 (log scale)');
});
