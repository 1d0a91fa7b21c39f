// The Teach mode's panel: name a concept, build its examples on the table and mark their roles,
// save or train it on the server with live progress, and check, retrain, rename or remove concepts.
// While an example is open the table edits that example's own History; the tab's is kept aside.

import { History } from './history.js';
import { randomLayout, mulberry32 } from './random-layout.js';
import * as teach from './teach.js';
import { colorOf, css, ROLE_COLORS } from './colors.js';
import { drawCurves } from './plot.js';
import { settleLandscape } from './landscape.js';

const $ = (id) => document.getElementById(id);
const SVG_NS = 'http://www.w3.org/2000/svg';
const SMALL_W = 96;
const SMALL_H = 48;
const LANDSCAPE_CELLS = 48;
const GALLERY_COUNT = 8;
const NO_ROLE = '#6b7482';
const READ_ONLY = 'this server has no library folder to change (start srem serve with --library DIR)';

function el(tag, attrs = {}, text = null) {
  const node = document.createElement(tag);
  for (const [k, v] of Object.entries(attrs)) node.setAttribute(k, v);
  if (text !== null) node.textContent = text;
  return node;
}

function svgEl(tag, attrs, parent) {
  const node = document.createElementNS(SVG_NS, tag);
  for (const [k, v] of Object.entries(attrs)) node.setAttribute(k, v);
  parent.appendChild(node);
  return node;
}

/** A small table as SVG: the scene's boxes in their colours, outlined by role. */
function sceneThumbnail(scene, roles) {
  const svg = document.createElementNS(SVG_NS, 'svg');
  svg.setAttribute('viewBox', `0 0 ${SMALL_W} ${SMALL_H}`);
  const boxes = teach.sceneBoxes(scene, roles);
  const t = teach.smallTable(boxes, SMALL_W, SMALL_H, scene.workspace);
  svgEl('rect', { x: t.workspace.left, y: t.workspace.top, width: t.workspace.width, height: t.workspace.height, fill: '#20252e' }, svg);
  t.boxes.forEach((b, i) => {
    const attrs = { x: b.left, y: b.top, width: Math.max(1, b.width), height: Math.max(1, b.height), fill: css(colorOf(boxes[i].object)) };
    if (b.role) Object.assign(attrs, { stroke: ROLE_COLORS[b.role], 'stroke-width': 2 });
    svgEl('rect', attrs, svg);
  });
  return svg;
}

/** A small table on a canvas: boxes {center, size, role} filled by role (a drawn sample). */
function sampleCanvas(objects) {
  const canvas = el('canvas', { width: SMALL_W, height: SMALL_H });
  const ctx = canvas.getContext('2d');
  const t = teach.smallTable(objects, SMALL_W, SMALL_H);
  ctx.fillStyle = '#20252e';
  ctx.fillRect(t.workspace.left, t.workspace.top, t.workspace.width, t.workspace.height);
  for (const b of t.boxes) {
    ctx.fillStyle = ROLE_COLORS[b.role] ?? NO_ROLE;
    ctx.fillRect(b.left, b.top, Math.max(1, b.width), Math.max(1, b.height));
  }
  return canvas;
}

/** Wires the panel. `hooks` are the page's: scene() (the table's scene as drawn), getHistory(),
 *  setHistory(history), markDirty(), reparse(), showLandscape(msg, info), clearLandscape(),
 *  setStatus(text, isError). */
export function createTeachPanel(client, hooks) {
  const model = {
    active: false,
    info: null,
    concepts: [],
    examples: [],
    open: -1,
    aside: null,
    tool: null,
    focus: null,
    attempted: false,
    train: null,
    shownSamples: null,
    gallery: null,
    landscapeConcept: null,
    lsInFlight: null,
    lsPending: false,
  };

  const editing = () => model.open >= 0;
  const current = () => model.examples[model.open] ?? null;

  /** [fewest, most] examples a set may have: the server's rule, from `welcome`. */
  function exampleLimits() {
    return model.info?.examples ?? [teach.MIN_EXAMPLES, teach.MAX_EXAMPLES];
  }

  function form() {
    return { name: $('teach-name').value.trim(), kind: $('teach-kind').value, words: teach.parseWords($('teach-words').value) };
  }

  function currentSet() {
    return teach.buildExampleSet({ ...form(), examples: model.examples.map((e) => ({ scene: e.history.present, roles: e.roles })) });
  }

  // ---------------------------------------------------------------- examples on the table

  function openExample(i) {
    if (i === model.open || !model.examples[i]) return;
    if (!editing()) model.aside = hooks.getHistory();
    model.open = i;
    hooks.clearLandscape();
    hooks.setHistory(model.examples[i].history);
    renderAll();
    requestLandscape();
  }

  /** Puts the tab's own scene back on the table. */
  function closeExample() {
    if (!editing()) return;
    const aside = model.aside;
    model.aside = null;
    model.open = -1;
    hooks.clearLandscape();
    hooks.setHistory(aside);
    renderAll();
  }

  function addExample(scene) {
    if (model.examples.length >= exampleLimits()[1]) {
      hooks.setStatus(`a concept takes at most ${exampleLimits()[1]} examples`, true);
      return;
    }
    model.examples.push({ history: new History(scene), roles: {} });
    openExample(model.examples.length - 1);
    const roles = teach.KIND_ROLES[$('teach-kind').value];
    setTool(roles[0]);
    hooks.setStatus(`example ${model.examples.length}: click boxes to mark the ${roles.join(' and ')} roles`);
  }

  function deleteExample(i) {
    if (i === model.open) closeExample();
    model.examples.splice(i, 1);
    if (model.open > i) model.open -= 1;
    renderAll();
  }

  function tabScene() {
    return (model.aside ?? hooks.getHistory()).present;
  }

  function setTool(tool) {
    model.tool = tool;
    if (tool) document.body.dataset.teachTool = tool;
    else delete document.body.dataset.teachTool;
    renderTools();
  }

  /** The table was clicked on object `id`: with a role tool active, that object takes the role. */
  function pick(id) {
    model.focus = id;
    const ex = current();
    if (ex && model.tool) {
      ex.roles = teach.setRole(ex.roles, id, model.tool);
      renderExamples();
      renderProblems();
      hooks.markDirty();
    }
    requestLandscape();
  }

  /** The open example's scene changed (an edit, undo or redo). */
  function sceneEdited() {
    if (!editing()) return;
    renderExamples();
    renderProblems();
    requestLandscape();
  }

  // ---------------------------------------------------------------- the concept's landscape

  /** Asks for the chosen concept's landscape over the open example (as drawn), for its focused
   *  subject or member; `loud` says why it cannot when roles are missing. */
  function requestLandscape(loud = false) {
    const name = model.landscapeConcept;
    const concept = model.concepts.find((c) => c.name === name);
    if (!concept || !editing()) return;
    if (model.lsInFlight) {
      model.lsPending = true;
      return;
    }
    const scene = hooks.scene();
    const ex = teach.exampleOf(concept.kind, { scene, roles: current().roles });
    const movers = concept.kind === 'shape' ? ex.members : ex.subjects;
    const missing = concept.kind === 'shape' ? ex.members.length < 2 : !ex.subjects.length || !ex.references.length;
    if (missing) {
      hooks.clearLandscape();
      if (loud) hooks.setStatus(`mark ${concept.kind === 'shape' ? 'members' : 'a subject and a reference'} in this example to see ${name}'s landscape`, true);
      return;
    }
    const object = movers.includes(model.focus) ? model.focus : movers[0];
    model.lsInFlight = client.send('concept_landscape', {
      name,
      scene,
      subjects: ex.subjects ?? [],
      references: ex.references ?? [],
      members: ex.members ?? [],
      object,
      cells: LANDSCAPE_CELLS,
    });
  }

  function landscapeSettled(id) {
    return id != null && settleLandscape(model, id, requestLandscape);
  }

  function toggleLandscape(name) {
    if (model.landscapeConcept === name) {
      model.landscapeConcept = null;
      hooks.clearLandscape();
    } else {
      model.landscapeConcept = name;
      $('ls-show').checked = true;
      if (!editing()) hooks.setStatus(`open an example (click a thumbnail) to see ${name}'s landscape on it`, true);
      requestLandscape(true);
    }
    renderConcepts();
  }

  // ---------------------------------------------------------------- training

  function problemsNow() {
    return teach.validate(currentSet(), model.concepts, exampleLimits());
  }

  function refuse(action, problems) {
    model.attempted = true;
    renderProblems();
    hooks.setStatus(`cannot ${action} yet: ${teach.problemText(problems[0])}`, true);
  }

  function startTrain() {
    const set = currentSet();
    const problems = teach.validate(set, model.concepts, exampleLimits());
    if (problems.length) return refuse('train', problems);
    const fields = { examples: set, seed: 0 };
    const steps = Math.round(Number($('teach-steps').value));
    if ($('teach-steps').value !== '' && steps > 0) fields.steps = steps;
    const id = client.send('train', fields);
    if (id === null) {
      hooks.setStatus('cannot train: the server is gone (reconnecting)', true);
      return;
    }
    model.train = { id, name: set.concept, status: 'running', step: 0, nSteps: 0, losses: [], samples: [], text: `starting to train ${set.concept}…` };
    document.body.dataset.train = 'running';
    hooks.setStatus(`training ${set.concept} on the server…`);
    renderTrain();
  }

  function onTrainMessage(msg) {
    const train = model.train;
    if (!train || msg.id !== train.id || train.status !== 'running') return;
    if (msg.type === 'queued') {
      train.text = `waiting for another tab's training to finish: place ${msg.position} in the queue`;
    } else if (msg.type === 'train_started') {
      train.nSteps = msg.n_steps;
      train.text = `training ${msg.concept}: step 0 / ${msg.n_steps}`;
    } else if (msg.type === 'train_progress') {
      train.step = msg.step;
      train.nSteps = msg.n_steps;
      train.losses.push(msg.loss);
      if (msg.samples?.length) train.samples = msg.samples;
      train.text = teach.progressText(msg);
    } else if (msg.type === 'trained') {
      train.status = 'done';
      train.step = train.nSteps;
      const c = msg.concept;
      train.text = `trained ${c.name} in ${Number(msg.wall_time_s).toFixed(1)} s${c.threshold != null ? `, threshold ${c.threshold.toFixed(3)}` : ''}`;
      setConcepts(msg.concepts);
      hooks.setStatus(`trained ${c.name}: “${c.words.join('”, “')}” work in the instruction box now`);
      showSamples(c.name);
    } else if (msg.type === 'cancelled') {
      train.status = 'cancelled';
      train.text = 'training cancelled; the library is unchanged';
      hooks.setStatus(train.text);
    } else if (msg.type === 'error') {
      train.status = 'error';
      train.text = msg.error?.message ?? 'training failed';
    }
    document.body.dataset.train = train.status;
    renderTrain();
  }

  // ---------------------------------------------------------------- the library's concepts

  function setConcepts(concepts) {
    model.concepts = concepts ?? [];
    if (model.landscapeConcept && !model.concepts.some((c) => c.name === model.landscapeConcept)) {
      model.landscapeConcept = null;
      hooks.clearLandscape();
    }
    document.body.dataset.concepts = String(model.concepts.length);
    renderConcepts();
    renderProblems();
    hooks.reparse();
  }

  async function act(action, done) {
    try {
      const result = await action();
      if (done) hooks.setStatus(done(result));
    } catch (err) {
      hooks.setStatus(err.message, true);
    }
  }

  function showSamples(name) {
    act(async () => {
      // A shape is drawn with as many members as the examples at hand have (4 without any).
      const counts = model.examples.map((e) => Object.values(e.roles).filter((r) => r === 'member').length).filter((n) => n >= 2);
      const nMembers = Math.min(counts.length ? counts[0] : 4, 12);
      const msg = await client.request('concept_samples', { name, count: GALLERY_COUNT, seed: 0, n_members: nMembers }, ['concept_samples']);
      model.gallery = { name: msg.name ?? name, samples: msg.samples ?? [] };
      renderGallery();
      return model.gallery;
    }, (g) => `${g.samples.length} samples of ${g.name}`);
  }

  function retrain(c) {
    $('teach-name').value = c.name;
    $('teach-kind').value = c.kind;
    $('teach-words').value = c.words.join(', ');
    renderAll();
    hooks.setStatus(`retraining ${c.name}: add examples (or upload ${teach.fileNameOf(c.name)}) and press Train`);
  }

  function rename(c) {
    const next = window.prompt(`New name for ${c.name} (lowercase letters, digits, _ or -)`, c.name);
    if (next === null || next.trim() === c.name) return;
    const newName = next.trim();
    if (!teach.isConceptName(newName)) {
      hooks.setStatus(`"${newName}" is not a concept name: use lowercase letters, digits, _ or -`, true);
      return;
    }
    act(async () => {
      await client.request('rename_concept', { name: c.name, new_name: newName }, ['concepts']);
      if ($('teach-name').value.trim() === c.name) $('teach-name').value = newName;
      if (model.gallery?.name === c.name) model.gallery.name = newName;
      renderAll();
    }, () => `renamed ${c.name} to ${newName}`);
  }

  function remove(c) {
    if (!window.confirm(`Remove the concept ${c.name} and its words from the library?`)) return;
    act(async () => {
      await client.request('remove_concept', { name: c.name }, ['concepts']);
      if (model.gallery?.name === c.name) model.gallery = null;
      renderGallery();
    }, () => `removed ${c.name}`);
  }

  // ---------------------------------------------------------------- files

  function download() {
    const set = currentSet();
    const blob = new Blob([JSON.stringify(set, null, 2)], { type: 'application/json' });
    const a = document.createElement('a');
    a.href = URL.createObjectURL(blob);
    a.download = teach.fileNameOf(set.concept);
    a.click();
    URL.revokeObjectURL(a.href);
  }

  async function upload(file) {
    let value;
    try {
      value = JSON.parse(await file.text());
    } catch (err) {
      throw new Error(`${file.name} is not JSON: ${err.message}`);
    }
    const read = teach.readExampleSet(value);
    closeExample();
    model.examples = read.examples.map((e) => ({ history: new History(e.scene), roles: e.roles }));
    $('teach-name').value = read.name;
    $('teach-kind').value = read.kind;
    $('teach-words').value = read.words.join(', ');
    renderAll();
    return `${file.name}: ${read.examples.length} examples of ${read.name}`;
  }

  function save() {
    const set = currentSet();
    const problems = teach.validate(set, model.concepts, exampleLimits());
    if (problems.length) return refuse('save', problems);
    act(async () => (await client.request('save_examples', { examples: set }, ['examples_saved'])).name, (name) => `saved ${teach.fileNameOf(name)} in the library folder`);
  }

  // ---------------------------------------------------------------- drawing the panel

  function renderAll() {
    renderBanner();
    renderTools();
    renderExamples();
    renderProblems();
    renderConcepts();
  }

  function renderBanner() {
    const banner = $('teach-banner');
    banner.hidden = !editing();
    const name = form().name || 'the new concept';
    $('teach-banner-text').textContent = editing() ? `Editing example ${model.open + 1} of ${model.examples.length} for ${name}` : '';
  }

  function renderTools() {
    const kind = $('teach-kind').value;
    for (const role of ['subject', 'reference', 'member', 'clear']) {
      const button = $(`teach-role-${role}`);
      button.hidden = role !== 'clear' && !teach.KIND_ROLES[kind].includes(role);
      button.disabled = !editing();
      button.setAttribute('aria-pressed', String(model.tool === role));
      if (ROLE_COLORS[role]) button.style.borderColor = model.tool === role ? ROLE_COLORS[role] : '';
    }
  }

  function renderExamples() {
    const strip = $('teach-examples');
    strip.replaceChildren();
    const kind = $('teach-kind').value;
    model.examples.forEach((ex, i) => {
      const problems = teach.exampleProblems(kind, teach.exampleOf(kind, { scene: ex.history.present, roles: ex.roles }));
      const div = el('div', { class: `example${i === model.open ? ' open' : ''}${problems.length ? ' incomplete' : ''}`, 'data-example': String(i), title: problems.length ? problems.join('; ') : 'ready' });
      div.appendChild(sceneThumbnail(ex.history.present, ex.roles));
      const caption = el('div', { class: 'caption' }, `${i + 1} ${problems.length ? '⚠' : '✓'}`);
      const del = el('button', { class: 'example-delete', title: `Delete example ${i + 1}` }, '×');
      del.addEventListener('click', (event) => {
        event.stopPropagation();
        deleteExample(i);
      });
      caption.appendChild(del);
      div.appendChild(caption);
      div.addEventListener('click', () => openExample(i));
      strip.appendChild(div);
    });
    $('teach-count').textContent = `${model.examples.length} / ${exampleLimits()[1]} examples`;
    const full = model.examples.length >= exampleLimits()[1];
    $('teach-new-random').disabled = full;
    $('teach-new-scene').disabled = full;
    document.body.dataset.teachExamples = String(model.examples.length);
  }

  function renderProblems() {
    const problems = problemsNow();
    if (!problems.length) model.attempted = false;
    const list = $('teach-errors');
    list.replaceChildren();
    list.classList.toggle('attempted', model.attempted);
    for (const p of problems) list.appendChild(el('li', { 'data-field': p.field }, teach.problemText(p)));
    for (const [field, id] of [['name', 'teach-name'], ['words', 'teach-words']]) {
      $(id).classList.toggle('invalid', model.attempted && problems.some((p) => p.field === field));
    }
    const locked = model.info?.writable === false;
    $('teach-train').title = locked ? READ_ONLY : problems.length ? `Fix first: ${teach.problemText(problems[0])}` : 'Train the concept on the server';
    renderBanner();
  }

  function renderTrain() {
    const train = model.train;
    const running = train?.status === 'running';
    $('teach-cancel').disabled = !running;
    $('teach-train').textContent = running ? 'Train again' : 'Train';
    const progress = $('teach-progress');
    progress.max = Math.max(1, train?.nSteps || 1);
    progress.value = train ? Math.min(train.step, progress.max) : 0;
    const text = $('teach-progress-text');
    text.textContent = train?.text ?? '';
    text.title = train ? teach.SAMPLE_QUALITY_MEANS : '';
    text.classList.toggle('error', train?.status === 'error');
    const losses = train?.losses ?? [];
    $('teach-loss').hidden = losses.length === 0;
    if (losses.length) drawCurves($('teach-loss'), [{ label: 'loss', values: losses }], losses.length - 1, losses.length);
    // Samples come every ~25 steps; the grid is redrawn only when a new batch arrives.
    const samples = train?.samples ?? [];
    if (samples !== model.shownSamples) {
      model.shownSamples = samples;
      const grid = $('teach-samples');
      grid.replaceChildren();
      for (const objects of samples) grid.appendChild(el('div', { class: 'sample' })).appendChild(sampleCanvas(objects));
    }
  }

  function renderConcepts() {
    const list = $('teach-concepts');
    list.replaceChildren();
    const locked = model.info?.writable === false;
    for (const c of model.concepts) {
      const li = el('li', { 'data-concept': c.name });
      const head = el('div', { class: 'concept-head' });
      head.append(el('span', { class: 'concept-name' }, c.name), el('span', { class: 'concept-kind' }, c.kind));
      head.appendChild(el('span', { class: `badge ${c.trained ? 'ok' : 'unknown'}` }, c.trained ? 'trained' : 'untrained'));
      if (c.builtin) head.appendChild(el('span', { class: 'badge unknown' }, 'builtin'));
      li.appendChild(head);
      li.appendChild(el('div', { class: 'concept-words' }, (c.words ?? []).join(', ')));
      const row = el('div', { class: 'row' });
      const buttons = [
        ['samples', 'Samples', 'Draw layouts from this concept alone', () => showSamples(c.name), !c.trained],
        ['landscape', 'Landscape', "This concept's energy over the open example, under the boxes", () => toggleLandscape(c.name), !c.trained],
        ['retrain', 'Retrain', 'Load its name, kind and words into the form to train it again', () => retrain(c), false],
        ['rename', 'Rename', 'Give it a new name', () => rename(c), locked],
        ['remove', 'Remove', 'Remove it and its words from the library', () => remove(c), locked],
      ];
      for (const [action, label, title, onclick, disabled] of buttons) {
        const b = el('button', { 'data-action': action, title: disabled && locked ? READ_ONLY : title }, label);
        b.disabled = disabled;
        if (action === 'landscape') b.setAttribute('aria-pressed', String(model.landscapeConcept === c.name));
        b.onclick = onclick;
        row.appendChild(b);
      }
      li.appendChild(row);
      list.appendChild(li);
    }
  }

  function renderGallery() {
    const grid = $('teach-gallery');
    grid.replaceChildren();
    const gallery = model.gallery;
    $('teach-gallery-title').textContent = gallery ? `Samples of ${gallery.name} (drawn from the concept alone)` : '';
    for (const s of gallery?.samples ?? []) {
      const div = el('div', { class: 'sample' });
      div.appendChild(sampleCanvas(s.objects));
      const caption = el('div', { class: 'caption' }, `E ${Number(s.energy).toFixed(2)} `);
      const verdict = s.satisfied === true ? ['ok', 'satisfied'] : s.satisfied === false ? ['bad', 'violated'] : ['unknown', 'no threshold'];
      caption.appendChild(el('span', { class: `badge ${verdict[0]}` }, verdict[1]));
      div.appendChild(caption);
      grid.appendChild(div);
    }
    document.body.dataset.teachGallery = String(gallery?.samples?.length ?? 0);
  }

  function renderLibrary() {
    const info = model.info;
    const locked = info?.writable === false;
    $('teach-library').textContent = info ? (locked ? 'read-only library' : `trains into ${info.library}`) : '';
    $('teach-library').title = locked ? READ_ONLY : '';
    for (const id of ['teach-train', 'teach-save']) $(id).disabled = locked;
  }

  function setActive(on) {
    model.active = on;
    $('teach-panel').hidden = !on;
    $('teach-toggle').setAttribute('aria-pressed', String(on));
    document.body.dataset.teach = on ? 'on' : 'off';
    if (!on) {
      closeExample();
      setTool(null);
      if (model.landscapeConcept) {
        model.landscapeConcept = null;
        renderConcepts();
      }
    }
  }

  // ---------------------------------------------------------------- wiring

  $('teach-toggle').onclick = () => setActive(!model.active);
  $('teach-back').onclick = closeExample;
  $('teach-new-random').onclick = () => {
    const rng = mulberry32((Math.random() * 2 ** 32) >>> 0);
    const shape = $('teach-kind').value === 'shape';
    addExample(randomLayout(rng, { count: shape ? 5 + Math.floor(rng() * 3) : 3 + Math.floor(rng() * 2) }));
  };
  $('teach-new-scene').onclick = () => addExample(JSON.parse(JSON.stringify(tabScene())));
  for (const role of ['subject', 'reference', 'member', 'clear']) {
    $(`teach-role-${role}`).onclick = () => setTool(model.tool === role ? null : role);
  }
  for (const id of ['teach-name', 'teach-words']) $(id).addEventListener('input', renderProblems);
  $('teach-kind').addEventListener('change', () => {
    if (model.tool && model.tool !== 'clear') setTool(teach.KIND_ROLES[$('teach-kind').value][0]);
    renderAll();
    hooks.markDirty();
  });
  $('teach-download').onclick = download;
  $('teach-upload').onchange = (event) => {
    const file = event.target.files[0];
    event.target.value = '';
    if (file) act(() => upload(file), (text) => `uploaded ${text}`);
  };
  $('teach-save').onclick = save;
  $('teach-train').onclick = startTrain;
  $('teach-cancel').onclick = () => client.send('cancel_training');
  document.addEventListener('keydown', (event) => {
    if (event.key === 'Escape' && model.tool) setTool(null);
  });

  client.on('welcome', (msg) => {
    model.info = msg.teach ?? null;
    renderLibrary();
    setConcepts(msg.concepts);
  });
  client.on('concepts', (msg) => setConcepts(msg.concepts));
  // The server is gone: a run it was training ended with the connection (its library is unchanged).
  client.on('closed', () => {
    if (model.train?.status !== 'running') return;
    model.train.status = 'error';
    model.train.text = 'the server is gone: the training stopped; the library is unchanged';
    document.body.dataset.train = 'error';
    renderTrain();
  });
  for (const type of ['queued', 'train_started', 'train_progress', 'trained', 'cancelled', 'error']) client.on(type, onTrainMessage);
  client.on('landscape', (msg) => {
    const name = model.landscapeConcept;
    if (landscapeSettled(msg.id) && editing() && name) hooks.showLandscape(msg, `${name}: energy of ${msg.object} moved over the table (log scale)`);
  });
  client.on('cancelled', (msg) => landscapeSettled(msg.id));
  client.on('error', (msg) => landscapeSettled(msg.id));

  renderAll();
  renderTrain();

  return {
    model,
    editing,
    /** Map object id -> role in the open example. */
    roles: () => new Map(Object.entries(current()?.roles ?? {})),
    pick,
    sceneEdited,
    requestLandscape: () => requestLandscape(false),
    closeExample,
    setActive,
  };
}
