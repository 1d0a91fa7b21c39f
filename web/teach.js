// Teaching a concept, as pure functions: roles marked on example scenes to docs/formats.md's example-set
// file and back, the checks a set must pass before it is saved or trained, and small-table drawing.

import { fitView, footprint, screenRect, workspaceRect } from './view.js';
import { WORKSPACE } from './random-layout.js';

// The server's rule (`teaching::EXAMPLES`), which `welcome.teach.examples` sends; these values
// stand in until it has.
export const MIN_EXAMPLES = 3;
export const MAX_EXAMPLES = 20;
export const MIN_MEMBERS = 3;

/** The roles each kind of concept marks. */
export const KIND_ROLES = { relation: ['subject', 'reference'], shape: ['member'] };

/** Whether `name` can name a concept (and its files): lowercase letters, digits, _ or -. */
export function isConceptName(name) {
  return typeof name === 'string' && name.length > 0 && name.length <= 64 && /^[a-z0-9_-]+$/.test(name);
}

/** A phrase as the lexicon keeps it: lowercase, runs of white space folded to one space. */
export function normalizeWords(phrase) {
  return String(phrase).trim().split(/\s+/).filter(Boolean).join(' ').toLowerCase();
}

/** The phrases of a comma-separated list, normalised, empty and repeated ones left out. */
export function parseWords(text) {
  const words = [];
  for (const part of String(text ?? '').split(',')) {
    const w = normalizeWords(part);
    if (w && !words.includes(w)) words.push(w);
  }
  return words;
}

/** `roles` (object id -> role) with `id` given `role`; a null or 'clear' role removes it. */
export function setRole(roles, id, role) {
  const next = { ...roles };
  if (role && role !== 'clear') next[id] = role;
  else delete next[id];
  return next;
}

/** The file's form of one example: {scene, subjects, references} for a relation, {scene, members}
 *  for a shape. Ids follow the scene's object order; roles of objects no longer in the scene, and
 *  roles the kind does not use, are left out. */
export function exampleOf(kind, { scene, roles }) {
  const having = (role) => scene.objects.filter((o) => roles[o.id] === role).map((o) => o.id);
  const copy = JSON.parse(JSON.stringify(scene));
  if (kind === 'shape') return { scene: copy, members: having('member') };
  return { scene: copy, subjects: having('subject'), references: having('reference') };
}

/** The version-1 example set of a concept (docs/formats.md), from examples {scene, roles}. */
export function buildExampleSet({ name, kind, words, examples }) {
  return { version: 1, concept: name, kind, words: [...words], examples: examples.map((e) => exampleOf(kind, e)) };
}

/** What keeps one file-form example from training, as sentences (none when it is fine). */
export function exampleProblems(kind, example) {
  const problems = [];
  if (kind === 'shape') {
    const n = example.members?.length ?? 0;
    if (n < MIN_MEMBERS) problems.push(`mark at least ${MIN_MEMBERS} members (${n} so far)`);
    return problems;
  }
  const subjects = example.subjects ?? [];
  const references = example.references ?? [];
  if (subjects.length === 0) problems.push('mark at least one subject');
  if (references.length === 0) problems.push('mark at least one reference');
  const both = subjects.filter((id) => references.includes(id));
  if (both.length) problems.push(`${both.join(', ')} cannot be both a subject and a reference`);
  return problems;
}

/** Every problem of an example set before it is saved or trained: [{field, index?, message}], with
 *  field one of 'name', 'kind', 'words', 'examples' or 'example' (then `index` is the example's).
 *  `concepts` (the library's summaries) adds clashes: a word of another concept, or the name of a
 *  concept of the other kind. A concept of the same name and kind is retrained, not a clash.
 *  `limits` is [fewest, most] examples, the server's rule. */
export function validate(set, concepts = [], limits = [MIN_EXAMPLES, MAX_EXAMPLES]) {
  const [minExamples, maxExamples] = limits;
  const problems = [];
  const { concept: name, kind, words = [], examples = [] } = set;
  if (!isConceptName(name)) {
    problems.push({ field: 'name', message: name ? `"${name}" is not a concept name: use lowercase letters, digits, _ or -` : 'give the concept a name' });
  }
  if (!KIND_ROLES[kind]) problems.push({ field: 'kind', message: 'choose relation or shape' });
  if (words.length === 0) problems.push({ field: 'words', message: 'give at least one word that will refer to it' });
  for (const c of concepts) {
    if (c.name === name) {
      if (c.kind !== kind) problems.push({ field: 'name', message: `a ${c.kind} named "${name}" is already in the library` });
      continue;
    }
    for (const w of words) {
      if ((c.words ?? []).includes(w)) problems.push({ field: 'words', message: `the word "${w}" already names the concept ${c.name}` });
    }
  }
  if (examples.length < minExamples || examples.length > maxExamples) {
    problems.push({ field: 'examples', message: `give ${minExamples} to ${maxExamples} examples (${examples.length} so far)` });
  }
  if (KIND_ROLES[kind]) {
    examples.forEach((example, index) => {
      for (const message of exampleProblems(kind, example)) problems.push({ field: 'example', index, message });
    });
  }
  return problems;
}

/** A problem as one line of text ("example 2: mark at least one subject"). */
export function problemText(problem) {
  return problem.field === 'example' ? `example ${problem.index + 1}: ${problem.message}` : problem.message;
}

/** Reads an example-set file's JSON back into {name, kind, words, examples: [{scene, roles}]};
 *  throws an Error naming the field at fault. */
export function readExampleSet(value) {
  const fail = (field, message) => {
    throw new Error(`${field}: ${message}`);
  };
  if (!value || typeof value !== 'object' || Array.isArray(value)) fail('example set', 'expected a JSON object');
  if (value.version !== 1) fail('version', `expected 1, got ${JSON.stringify(value.version)}`);
  if (typeof value.concept !== 'string') fail('concept', 'expected the concept name');
  if (!KIND_ROLES[value.kind]) fail('kind', `expected "relation" or "shape", got ${JSON.stringify(value.kind)}`);
  if (!Array.isArray(value.words) || value.words.some((w) => typeof w !== 'string')) fail('words', 'expected an array of phrases');
  if (!Array.isArray(value.examples)) fail('examples', 'expected an array of examples');
  const lists = value.kind === 'shape' ? { members: 'member' } : { subjects: 'subject', references: 'reference' };
  const examples = value.examples.map((item, i) => {
    const field = `examples[${i}]`;
    const scene = item?.scene;
    if (!scene || !Array.isArray(scene.objects) || !scene.workspace) fail(`${field}.scene`, 'expected a version-1 scene');
    const ids = new Set(scene.objects.map((o) => o.id));
    let roles = {};
    for (const [key, role] of Object.entries(lists)) {
      const list = item[key] ?? [];
      if (!Array.isArray(list)) fail(`${field}.${key}`, 'expected an array of ids');
      list.forEach((id, k) => {
        if (!ids.has(id)) fail(`${field}.${key}[${k}]`, `no object with id ${JSON.stringify(id)} in this example's scene`);
        if (roles[id]) fail(`${field}.${key}[${k}]`, `${id} already has the role ${roles[id]}`);
        roles = setRole(roles, id, role);
      });
    }
    return { scene: JSON.parse(JSON.stringify(scene)), roles };
  });
  return { name: value.concept, kind: value.kind, words: value.words.map(normalizeWords).filter(Boolean), examples };
}

/** The example-set file's name for a concept. */
export function fileNameOf(name) {
  return `${isConceptName(name) ? name : 'concept'}.examples.json`;
}

/** What a training's `sample_quality` measures, for the person reading the progress line. */
export const SAMPLE_QUALITY_MEANS =
  "samples like the examples: the share of the training's own recent samples (the negatives it pushes the energy up at) that the examples' statistics call satisfied. It rises while the energy learns where the examples lie and falls again as training pushes the samples out of there, so it is no score of the concept: the threshold when training ends and the gallery's verdicts are";

/** One line about a `train_progress` message. */
export function progressText(msg) {
  const parts = [`step ${msg.step} / ${msg.n_steps}`];
  if (Number.isFinite(msg.loss)) parts.push(`loss ${msg.loss.toFixed(3)}`);
  if (Number.isFinite(msg.sample_quality)) parts.push(`samples like the examples ${Math.round(100 * msg.sample_quality)}% (ⓘ)`);
  return parts.join(' · ');
}

/** Screen rectangles of a small table `width` × `height` pixels: the workspace and every box
 *  {center, size, role} (world metres), in order, each {left, top, width, height, role}. */
export function smallTable(boxes, width, height, workspace = WORKSPACE, margin = 2) {
  const view = fitView(workspace, width, height, margin);
  return {
    workspace: workspaceRect(view, workspace),
    boxes: boxes.map((b) => ({ ...screenRect(view, footprint({ size: b.size, yaw: b.yaw ?? 0 }, b.center)), role: b.role ?? null })),
  };
}

/** The boxes of a scene for `smallTable`, each with its role in `roles` (or null). */
export function sceneBoxes(scene, roles = {}) {
  return scene.objects.map((o) => ({ center: [o.position[0], o.position[1]], size: o.size, yaw: o.yaw ?? 0, role: roles[o.id] ?? null, object: o }));
}
