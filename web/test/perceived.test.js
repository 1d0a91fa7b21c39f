import { test } from 'node:test';
import assert from 'node:assert/strict';
import { perceivedSummary } from '../perceived.js';

// The Camera panel's account of a perceived scene matched to the tab's.
const object = (id, color, category, x, y) => ({ id, color, category, size: [0.04, 0.04, 0.04], position: [x, y, 0.02], yaw: 0 });
const known = { version: 1, objects: [object('o1', 'red', 'cube', 0.4, 0), object('o2', 'yellow', 'cylinder', 0.5, 0.2), object('o3', 'blue', 'bowl', 0.6, -0.3)] };
const matching = {
  scene: { version: 1, objects: [object('o2', 'yellow', 'cylinder', 0.501, 0.2), object('p1', 'green', 'ring', 0.3, 0.3), object('o1', 'red', 'cube', 0.404, 0)] },
  matched: [
    { id: 'o2', perceived_id: 'p1', perceived_category: 'object', distance_m: 0.001 },
    { id: 'o1', perceived_id: 'p3', perceived_category: 'cube', distance_m: 0.004 },
  ],
  not_seen: ['o3'],
  added: ['p1'],
};

test('the summary names what matched, what was not seen and what is new', () => {
  const s = perceivedSummary(matching, known);
  assert.equal(s.summary, '2 of 3 objects matched, keeping their ids; not seen: o3 (blue bowl); new: p1 (green ring).');
  assert.deepEqual(s.notSeen, ['o3']);
  assert.deepEqual(s.added, ['p1']);
  assert.equal(s.scene, matching.scene);
});

test('each line says what perception called the object', () => {
  const [cylinder, ring, cube] = perceivedSummary(matching, known).lines;
  assert.match(cylinder, /^o2: yellow cylinder at x 0\.501 .*\(seen as p1, its shape unclear, kept as cylinder\)$/);
  assert.match(ring, /^p1: green ring .*\(new: matches no object of the scene\)$/);
  assert.match(cube, /\(seen as p3\)$/);
});

test('a scene with everything matched says only that', () => {
  const all = { ...matching, not_seen: [], added: [], scene: { version: 1, objects: [matching.scene.objects[0], matching.scene.objects[2]] } };
  assert.equal(perceivedSummary(all, { version: 1, objects: known.objects.slice(0, 2) }).summary, '2 of 2 objects matched, keeping their ids.');
});
