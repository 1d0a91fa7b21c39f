import { test } from 'node:test';
import assert from 'node:assert/strict';
import * as teach from '../teach.js';
import { randomLayout, mulberry32 } from '../random-layout.js';

const scene = (n = 4, seed = 1) => randomLayout(mulberry32(seed), { count: n });

const relationExample = (seed) => ({ scene: scene(3, seed), roles: { o1: 'subject', o2: 'reference' } });
const shapeExample = (seed) => ({ scene: scene(5, seed), roles: { o1: 'member', o2: 'member', o4: 'member' } });

const relationSet = (n = 3) => teach.buildExampleSet({ name: 'near_test', kind: 'relation', words: ['near test'], examples: Array.from({ length: n }, (_, i) => relationExample(i)) });

test('concept names are lowercase letters, digits, _ or -', () => {
  for (const ok of ['near', 'near_test', 'left-of', 'c3', '3d']) assert.ok(teach.isConceptName(ok), ok);
  for (const bad of ['', 'Near', 'near test', 'près', 'a/b', '../x', 'x'.repeat(65), null]) assert.ok(!teach.isConceptName(bad), String(bad));
});

test('words are split on commas, normalised like the lexicon, without empties or repeats', () => {
  assert.deepEqual(teach.parseWords(' Near,  close   to ,,near, next TO '), ['near', 'close to', 'next to']);
  assert.deepEqual(teach.parseWords(''), []);
  assert.deepEqual(teach.parseWords(' , '), []);
});

test('setRole sets, replaces and clears a role without touching the old roles', () => {
  const a = { o1: 'subject' };
  const b = teach.setRole(a, 'o2', 'reference');
  assert.deepEqual(a, { o1: 'subject' });
  assert.deepEqual(b, { o1: 'subject', o2: 'reference' });
  assert.deepEqual(teach.setRole(b, 'o1', 'reference'), { o1: 'reference', o2: 'reference' });
  assert.deepEqual(teach.setRole(b, 'o1', 'clear'), { o2: 'reference' });
  assert.deepEqual(teach.setRole(b, 'o2', null), { o1: 'subject' });
});

test('examples in the file form: relation roles to subjects and references, shape roles to members', () => {
  const s = scene(4);
  const roles = { o3: 'subject', o1: 'subject', o2: 'reference', o4: 'member', gone: 'subject' };
  const relation = teach.exampleOf('relation', { scene: s, roles });
  assert.deepEqual(Object.keys(relation).sort(), ['references', 'scene', 'subjects']);
  assert.deepEqual(relation.subjects, ['o1', 'o3'], 'in scene order, deleted objects left out');
  assert.deepEqual(relation.references, ['o2']);
  assert.deepEqual(relation.scene, s);
  assert.notEqual(relation.scene, s, 'the scene is a copy');
  const shape = teach.exampleOf('shape', { scene: s, roles });
  assert.deepEqual(shape, { scene: s, members: ['o4'] });
});

test('an example set follows docs/formats.md version 1', () => {
  const set = relationSet(3);
  assert.equal(set.version, 1);
  assert.equal(set.concept, 'near_test');
  assert.equal(set.kind, 'relation');
  assert.deepEqual(set.words, ['near test']);
  assert.equal(set.examples.length, 3);
  for (const ex of set.examples) {
    assert.deepEqual(ex.subjects, ['o1']);
    assert.deepEqual(ex.references, ['o2']);
    assert.equal(ex.scene.version, 1);
  }
  assert.deepEqual(teach.validate(set), []);
});

test('validation: name, words, 3 to 20 examples', () => {
  const fields = (set, concepts) => teach.validate(set, concepts).map((p) => p.field);
  assert.deepEqual(fields({ ...relationSet(), concept: 'Near Test' }), ['name']);
  assert.deepEqual(fields({ ...relationSet(), concept: '' }), ['name']);
  assert.deepEqual(fields({ ...relationSet(), words: [] }), ['words']);
  assert.deepEqual(fields({ ...relationSet(), kind: 'blob' }), ['kind']);
  assert.deepEqual(fields(relationSet(2)), ['examples']);
  assert.deepEqual(fields(relationSet(20)), []);
  assert.deepEqual(fields(relationSet(21)), ['examples']);
  assert.match(teach.problemText(teach.validate(relationSet(2))[0]), /3 to 20 examples \(2 so far\)/);
});

test('validation: a relation example needs a subject and a reference, and no id in both', () => {
  const set = relationSet(3);
  set.examples[0].subjects = [];
  set.examples[2].references = [];
  set.examples[1].references = ['o2', 'o1'];
  const problems = teach.validate(set);
  assert.deepEqual(problems.map((p) => [p.field, p.index]), [['example', 0], ['example', 1], ['example', 2]]);
  assert.equal(teach.problemText(problems[0]), 'example 1: mark at least one subject');
  assert.match(problems[1].message, /o1 cannot be both a subject and a reference/);
  assert.equal(teach.problemText(problems[2]), 'example 3: mark at least one reference');
});

test('validation: a shape example needs at least 3 members', () => {
  const examples = [shapeExample(1), shapeExample(2), { scene: scene(5, 3), roles: { o1: 'member', o2: 'member', o3: 'subject' } }];
  const set = teach.buildExampleSet({ name: 'triangle', kind: 'shape', words: ['triangle'], examples });
  const problems = teach.validate(set);
  assert.deepEqual(problems.map((p) => p.index), [2]);
  assert.match(problems[0].message, /at least 3 members \(2 so far\)/);
  // Relation roles do not count for a shape, and the other way round.
  const asRelation = teach.buildExampleSet({ name: 'triangle', kind: 'relation', words: ['triangle'], examples });
  assert.equal(teach.validate(asRelation).length, 5, 'two problems each in the first two, a missing reference in the third');
});

test('validation: clashes with the library, but retraining the same concept is fine', () => {
  const concepts = [
    { name: 'left', kind: 'relation', words: ['left of', 'left'], trained: true, builtin: true },
    { name: 'near_test', kind: 'relation', words: ['near test'], trained: true, builtin: false },
    { name: 'circle', kind: 'shape', words: ['circle'], trained: true, builtin: true },
  ];
  assert.deepEqual(teach.validate(relationSet(), concepts), [], 'same name and kind: a retrain');
  const clash = teach.validate({ ...relationSet(), words: ['near test', 'left of'] }, concepts);
  assert.deepEqual(clash.map((p) => p.message), ['the word "left of" already names the concept left']);
  const kind = teach.validate({ ...relationSet(), concept: 'circle', words: ['round'] }, concepts);
  assert.deepEqual(kind.map((p) => p.message), ['a shape named "circle" is already in the library']);
});

test('an example set file reads back into the roles it was built from', () => {
  const examples = [relationExample(1), relationExample(2), { scene: scene(4, 3), roles: { o4: 'subject', o1: 'subject', o3: 'reference' } }];
  const set = teach.buildExampleSet({ name: 'near_test', kind: 'relation', words: ['near test', 'close by'], examples });
  const read = teach.readExampleSet(JSON.parse(JSON.stringify(set)));
  assert.equal(read.name, 'near_test');
  assert.equal(read.kind, 'relation');
  assert.deepEqual(read.words, ['near test', 'close by']);
  assert.deepEqual(read.examples, examples);
  const shapes = teach.buildExampleSet({ name: 'arc', kind: 'shape', words: ['arc'], examples: [shapeExample(1)] });
  assert.deepEqual(teach.readExampleSet(shapes).examples, [shapeExample(1)]);
});

test('reading a bad example set names the field at fault', () => {
  const good = () => JSON.parse(JSON.stringify(relationSet()));
  assert.throws(() => teach.readExampleSet([]), /example set: expected a JSON object/);
  assert.throws(() => teach.readExampleSet({ ...good(), version: 2 }), /^Error: version: expected 1, got 2$/);
  assert.throws(() => teach.readExampleSet({ ...good(), kind: 'pose' }), /kind: expected "relation" or "shape"/);
  assert.throws(() => teach.readExampleSet({ ...good(), words: 'near' }), /words: expected an array/);
  const missing = good();
  missing.examples[1].references = ['o9'];
  assert.throws(() => teach.readExampleSet(missing), /examples\[1\]\.references\[0\]: no object with id "o9"/);
  const both = good();
  both.examples[2].references = ['o2', 'o1'];
  assert.throws(() => teach.readExampleSet(both), /examples\[2\]\.references\[1\]: o1 already has the role subject/);
  const noScene = good();
  delete noScene.examples[0].scene;
  assert.throws(() => teach.readExampleSet(noScene), /examples\[0\]\.scene: expected a version-1 scene/);
});

test('file names and progress lines', () => {
  assert.equal(teach.fileNameOf('near_test'), 'near_test.examples.json');
  assert.equal(teach.fileNameOf('Bad name'), 'concept.examples.json');
  assert.equal(teach.progressText({ step: 120, n_steps: 1400, loss: -0.12, sample_quality: 0.423 }), 'step 120 / 1400 · loss -0.120 · samples like the examples 42% (ⓘ)');
  assert.equal(teach.progressText({ step: 0, n_steps: 10, loss: null, sample_quality: null }), 'step 0 / 10');
});

test('small tables: the workspace fills the canvas and boxes land where their centres are', () => {
  const box = { center: [0.5, 0], size: [0.1, 0.2], role: 'subject' };
  const corner = { center: [0.25, -0.5], size: [0.02, 0.02] };
  const t = teach.smallTable([box, corner], 96, 48, undefined, 0);
  assert.deepEqual(t.workspace, { left: 0, top: 0, width: 96, height: 48 });
  const [b, c] = t.boxes;
  assert.equal(b.role, 'subject');
  assert.ok(Math.abs(b.left + b.width / 2 - 48) < 1e-9 && Math.abs(b.top + b.height / 2 - 24) < 1e-9, 'centre in the middle');
  assert.ok(Math.abs(b.width - 0.2 * 96) < 1e-9 && Math.abs(b.height - 0.1 * 96) < 1e-9, 'screen right is +y, down is +x');
  assert.equal(c.role, null);
  assert.ok(Math.abs(c.left + c.width / 2) < 1e-9 && Math.abs(c.top + c.height / 2) < 1e-9, 'x min, y min is the top left');
  const s = scene(3);
  const boxes = teach.sceneBoxes(s, { o2: 'reference' });
  assert.deepEqual(boxes.map((x) => x.role), [null, 'reference', null]);
  assert.deepEqual(boxes[0].center, s.objects[0].position.slice(0, 2));
});
