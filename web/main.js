// The workbench page: wires the pure modules to the DOM and to the server's WebSocket API.
// State lives here; every edit makes a new scene version (history.js), drawn by `render`.

import { Client } from './client.js';
import { fitView, toScreen, toWorld, zoomAt, panBy, footprint, screenRect, workspaceRect, hitTest, onHandle, handlePixel } from './view.js';
import * as edit from './edit.js';
import { History } from './history.js';
import { Replay, framesPerTick, verdictsOf, goalCenters, actionLines, termLabel } from './replay.js';
import { colorOf, css, textColorOn, heatColor, ROLE_COLORS } from './colors.js';
import { buildTree, underline, byteSpanToChars, rolesOf, applySuggestion } from './tree.js';
import { seriesOf, drawCurves, SERIES_COLORS } from './plot.js';
import { heatmapPixels, descentArrows, settleLandscape } from './landscape.js';
import { createTeachPanel } from './teach-panel.js';
import { badgeOf, frameCenters, executedScene, executeSettings, executionSummary, SPEEDS } from './execution.js';
import { createCameraPanel } from './camera-panel.js';
import { createArmPanel } from './arm-panel.js';

const $ = (id) => document.getElementById(id);
const SVG_NS = 'http://www.w3.org/2000/svg';
const SETTINGS_FIELDS = ['steps', 'chains', 'noise', 'step_size', 'seed'];

const state = {
  history: null,
  selected: null,
  view: null,
  parsed: null,
  tree: [],
  hoverIds: null,
  parseId: 0,
  plan: null,
  replay: new Replay(),
  landscape: null,
  landscapeImage: null,
  landscapeEl: null,
  lsInFlight: null,
  lsPending: false,
  nLandscapes: 0,
  drag: null,
  defaults: null,
  dirty: true,
  // The simulated arm (the welcome's `robot`), the execution shown, and the 3D view once open.
  robot: null,
  execution: null,
  view3d: null,
  view3dLoading: null,
  goalKey: '',
  // The arm preview's tool path on the table, world metres.
  armPath: null,
  // What the table's SVG was last drawn with: its scene, centres and object groups by id.
  drawn: null,
};

const client = new Client(`${location.protocol === 'https:' ? 'wss' : 'ws'}://${location.host}/ws`);
// While it edits an example, the table shows that example's History and the tab's waits aside.
const teach = createTeachPanel(client, {
  scene,
  getHistory: () => state.history,
  setHistory,
  markDirty,
  reparse: () => scheduleParse(0),
  showLandscape,
  clearLandscape,
  setStatus,
});

const camera = createCameraPanel(client, {
  usePerceived: (perceived) => {
    if (teach.editing()) {
      setStatus('the camera looks at the tab\'s scene: press "Back to scene" first', true);
      return;
    }
    commit(perceived);
    setStatus('the scene is now what the camera saw (Ctrl+Z undoes it): plan on it');
  },
  setStatus,
});

const arm = createArmPanel(client, {
  planDone: () => Boolean(state.plan?.result) && !teach.editing(),
  setPath: (points) => {
    state.armPath = points;
    state.view3d?.setPath(points);
    markDirty();
  },
  acceptScene: (next) => {
    commit(next);
    setStatus('the arm\'s scene is now the editor\'s (Ctrl+Z undoes it)');
  },
  setStatus,
});

// ---------------------------------------------------------------- helpers

function scene() {
  return state.drag?.scene ?? state.history.present;
}

function setStatus(text, isError = false) {
  const el = $('status');
  el.textContent = text;
  el.title = text;
  el.classList.toggle('error', isError);
}

function svgEl(tag, attrs = {}, parent = null) {
  const el = document.createElementNS(SVG_NS, tag);
  for (const [k, v] of Object.entries(attrs)) el.setAttribute(k, v);
  if (parent) parent.appendChild(el);
  return el;
}

function planTerms() {
  return state.plan?.terms?.length ? state.plan.terms : (state.parsed?.terms ?? []);
}

/** Whether the table shows where the plan ends: the replay at its end (or no frames) once the
 *  plan is done. Then the ★ chain shows the plan's settled goal, another chain its raw end. */
function showingEnd() {
  const plan = state.plan;
  return Boolean(plan?.result) && (state.replay.length === 0 || (state.replay.atEnd && !state.replay.live));
}

/** Whether the table shows the plan's goal (`plan.goal`, what Accept applies). */
function showingGoal() {
  return showingEnd() && state.plan.chosen === state.plan.result.best_chain;
}

/** Centres drawn on the table: the plan's goal or a chain's end at the end of a done plan, the
 *  replay's frame (or the latest live frame) while a plan is shown, else the scene's. */
function displayCenters() {
  const shown = executionFrame();
  if (shown) return frameCenters(shown, scene());
  const plan = state.plan;
  const frame = state.replay.current;
  if (showingGoal()) return goalCenters(plan.result, scene());
  if (showingEnd()) return plan.result.chains[plan.chosen].centers;
  if (plan && frame) return frame.centers;
  return edit.centersOf(scene());
}

function markDirty() {
  state.dirty = true;
}

// ---------------------------------------------------------------- drawing the table

/** The table's view transform, fitted to the table's size when there is none (at the start, and
 *  after a resize or Fit view). */
function tableView() {
  if (!state.view) {
    const svg = $('table');
    state.view = fitView(scene().workspace, svg.clientWidth || 800, svg.clientHeight || 500);
  }
  return state.view;
}

function render() {
  const svg = $('table');
  const width = svg.clientWidth || 800;
  const height = svg.clientHeight || 500;
  const current = scene();
  const view = tableView();
  svg.replaceChildren();
  const ws = workspaceRect(view, current.workspace);
  svgEl('rect', { x: ws.left, y: ws.top, width: ws.width, height: ws.height, fill: '#20252e', stroke: '#5b6474', 'stroke-width': 1.5 }, svg);

  if ($('ls-show').checked && state.landscapeImage && state.landscape) {
    const l = state.landscape;
    const r = screenRect(view, { mins: [l.x_range[0], l.y_range[0]], maxs: [l.x_range[1], l.y_range[1]] });
    // One image element per heatmap, kept across redraws: a new one would decode the PNG again.
    if (state.landscapeEl?.getAttribute('href') !== state.landscapeImage) {
      state.landscapeEl = svgEl('image', { href: state.landscapeImage, preserveAspectRatio: 'none', opacity: 0.85, id: 'landscape-image' });
    }
    for (const [k, v] of Object.entries({ x: r.left, y: r.top, width: r.width, height: r.height })) state.landscapeEl.setAttribute(k, v);
    svg.appendChild(state.landscapeEl);
  }

  // The robot sits at the top edge (x min), facing +x (screen down).
  const base = toScreen(view, [current.workspace.x[0], 0]);
  svgEl('path', { d: `M ${base[0] - 14} ${base[1] - 4} L ${base[0] + 14} ${base[1] - 4} L ${base[0]} ${base[1] - 18} Z`, fill: '#5b6474' }, svg);
  const robotLabel = svgEl('text', { x: base[0] + 18, y: base[1] - 8, class: 'axis-label' }, svg);
  robotLabel.textContent = 'robot  (↓ +x, → +y)';

  const roles = teach.editing() ? teach.roles() : rolesOf(state.tree);
  const centers = displayCenters();
  const plan = state.plan;

  if (plan && state.replay.length > 0) {
    for (const id of plan.movable ?? []) {
      const i = current.objects.findIndex((o) => o.id === id);
      if (i < 0 || !plan.startCenters[i]) continue;
      const r = screenRect(view, footprint(current.objects[i], plan.startCenters[i]));
      svgEl('rect', { x: r.left, y: r.top, width: r.width, height: r.height, fill: 'none', stroke: css(colorOf(current.objects[i])), 'stroke-dasharray': '4 3', opacity: 0.7, class: 'ghost' }, svg);
      const from = toScreen(view, plan.startCenters[i]);
      const to = toScreen(view, centers[i]);
      svgEl('line', { x1: from[0], y1: from[1], x2: to[0], y2: to[1], stroke: '#8a94a3', 'stroke-dasharray': '2 3' }, svg);
    }
  }

  current.objects.forEach((object, i) => {
    const rgb = colorOf(object);
    const r = screenRect(view, footprint(object, centers[i]));
    const g = svgEl('g', { 'data-id': object.id, class: 'obj' }, svg);
    const round = ['cylinder', 'bowl', 'ring', 'plate', 'cup', 'ball', 'sphere'].includes(String(object.category).toLowerCase().replace(/s$/, ''));
    const rx = round ? Math.min(r.width, r.height) / 2 : 3;
    const isRing = String(object.category).toLowerCase().startsWith('ring');
    svgEl('rect', {
      x: r.left, y: r.top, width: r.width, height: r.height, rx,
      fill: isRing ? 'none' : css(rgb, 0.92),
      stroke: isRing ? css(rgb) : 'rgba(0,0,0,0.5)',
      'stroke-width': isRing ? Math.max(3, Math.min(r.width, r.height) * 0.18) : 1,
    }, g);
    const role = roles.get(object.id);
    const hovered = state.hoverIds?.includes(object.id);
    if (role || hovered) {
      svgEl('rect', { x: r.left - 4, y: r.top - 4, width: r.width + 8, height: r.height + 8, rx: rx + 3, fill: 'none', stroke: hovered ? '#ffffff' : ROLE_COLORS[role], 'stroke-width': hovered ? 3 : 2, 'stroke-dasharray': hovered ? '' : '5 3', class: `role-${role ?? 'hover'}` }, g);
    }
    if (state.selected === object.id) {
      svgEl('rect', { x: r.left - 2, y: r.top - 2, width: r.width + 4, height: r.height + 4, rx: rx + 1, fill: 'none', stroke: '#fff', 'stroke-width': 1.5 }, g);
    }
    const label = svgEl('text', { x: r.left + r.width / 2, y: r.top + r.height + 12, 'text-anchor': 'middle', class: 'obj-label' }, g);
    label.textContent = `${object.id} ${object.color} ${object.category}`;
    if (!isRing && r.width > 18) {
      const mark = svgEl('text', { x: r.left + r.width / 2, y: r.top + r.height / 2 + 4, 'text-anchor': 'middle', 'font-size': 10, fill: textColorOn(rgb), 'pointer-events': 'none' }, g);
      mark.textContent = object.id;
    }
  });

  // The arm preview's tool path, from above.
  if (state.armPath?.length) {
    const d = state.armPath.map((p, k) => {
      const [x, y] = toScreen(view, [p[0], p[1]]);
      return `${k ? 'L' : 'M'} ${x} ${y}`;
    }).join(' ');
    svgEl('path', { d, fill: 'none', stroke: '#ffc914', 'stroke-width': 1.5, 'stroke-dasharray': '5 3', class: 'arm-path' }, svg);
  }

  // While an execution is shown: where the plan wanted each object, dashed.
  for (const g of state.execution?.goal?.objects ?? []) {
    const i = current.objects.findIndex((o) => o.id === g.id);
    if (i < 0) continue;
    const r = screenRect(view, footprint(current.objects[i], [g.position[0], g.position[1]]));
    svgEl('rect', { x: r.left, y: r.top, width: r.width, height: r.height, fill: 'none', stroke: '#ffffff', 'stroke-dasharray': '3 3', opacity: 0.55, class: 'exec-goal', 'data-id': g.id }, svg);
  }

  if ($('ls-show').checked && $('ls-arrows').checked && state.landscape) {
    const arrows = svgEl('g', { id: 'landscape-arrows', stroke: 'rgba(255,255,255,0.75)', 'stroke-width': 1.2 }, svg);
    for (const a of descentArrows(state.landscape, 4, 0.035)) {
      const p = toScreen(view, a.from);
      const q = toScreen(view, a.to);
      const angle = Math.atan2(q[1] - p[1], q[0] - p[0]);
      const head = 4;
      svgEl('path', {
        d: `M ${p[0]} ${p[1]} L ${q[0]} ${q[1]} M ${q[0]} ${q[1]} L ${q[0] - head * Math.cos(angle - 0.5)} ${q[1] - head * Math.sin(angle - 0.5)} M ${q[0]} ${q[1]} L ${q[0] - head * Math.cos(angle + 0.5)} ${q[1] - head * Math.sin(angle + 0.5)}`,
        fill: 'none',
      }, arrows);
    }
  }

  const selected = current.objects.find((o) => o.id === state.selected);
  if (selected && !plan) {
    const [hx, hy] = handlePixel(view, selected);
    svgEl('rect', { x: hx - 5, y: hy - 5, width: 10, height: 10, fill: '#fff', stroke: '#000', class: 'resize-handle', 'data-handle': selected.id }, svg);
  }
  state.dirty = false;
  const groups = new Map([...svg.querySelectorAll('g.obj')].map((g) => [g.dataset.id, g]));
  state.drawn = { scene: current, centers, groups };
  follow3d(current, centers);
}

/** Slides the drawn boxes to `centers` without redrawing the table (while an execution runs). */
function moveTable(centers) {
  const { scene: drawnScene, centers: drawnAt, groups } = state.drawn;
  const current = scene();
  if (current !== drawnScene || !state.view) {
    render();
    return;
  }
  current.objects.forEach((o, i) => {
    const from = toScreen(tableView(), drawnAt[i]);
    const to = toScreen(tableView(), centers[i]);
    groups.get(o.id)?.setAttribute('transform', `translate(${to[0] - from[0]} ${to[1] - from[1]})`);
  });
  state.dirty = false;
  follow3d(current, centers);
}

/** The 3D view shows what the table shows: an execution's frame, else the objects at the table's
 *  centres (a plan's replay moves them too), with the goal's ghosts once there is one. */
function follow3d(current, centers) {
  const view3d = state.view3d;
  if (!view3d) return;
  const shown = executionFrame();
  if (shown) {
    view3d.setScene(current);
    view3d.setFrame(shown, shown.links);
  } else {
    view3d.setScene(edit.applyCenters(current, centers));
    view3d.setArm(state.robot.home_links, false);
  }
  const plan = state.plan;
  const goal = state.execution?.goal ?? (plan?.result ? edit.applyCenters(current, goalCenters(plan.result, current)) : null);
  const key = goal ? JSON.stringify(goal.objects.map((o) => [o.id, o.position])) : '';
  if (key !== state.goalKey) {
    state.goalKey = key;
    view3d.setGoal(goal);
  }
  view3d.select(state.selected);
}

// ---------------------------------------------------------------- scene changes

function sceneChanged({ send = true } = {}) {
  // An example's scene stays in the page: the server keeps the tab's own scene.
  if (send && !teach.editing()) client.send('set_scene', { scene: state.history.present });
  teach.sceneEdited();
  camera.sceneChanged();
  arm.planChanged();
  if (state.selected && !scene().objects.some((o) => o.id === state.selected)) state.selected = null;
  updateButtons();
  updateObjectSelect();
  scheduleParse(0);
  markDirty();
}

function commit(next) {
  state.history.push(next);
  discardPlan();
  sceneChanged();
}

/** Shows another scene history on the table (a teach example's, or the tab's own again). */
function setHistory(history) {
  state.history = history;
  state.selected = null;
  discardPlan();
  sceneChanged({ send: false });
}

function updateButtons() {
  $('undo').disabled = !state.history.canUndo;
  $('redo').disabled = !state.history.canRedo;
  const has = Boolean(state.selected);
  $('obj-duplicate').disabled = !has;
  $('obj-delete').disabled = !has;
  const sel = scene().objects.find((o) => o.id === state.selected);
  $('selection-info').textContent = sel
    ? `${sel.id}: ${sel.color} ${sel.category}, x ${sel.position[0].toFixed(3)} y ${sel.position[1].toFixed(3)}, size ${sel.size[0].toFixed(3)} × ${sel.size[1].toFixed(3)}`
    : '';
  const done = Boolean(state.plan?.result);
  const onGoal = done && state.plan.chosen === state.plan.result.best_chain;
  $('accept').disabled = !onGoal;
  $('accept').title = done && !onGoal ? 'Accept applies the plan\'s goal: pick the ★ chain to see it' : 'Move every object to the plan\'s goal (Ctrl+Z undoes it)';
  $('discard').disabled = !state.plan;
  const ex = state.execution;
  const running = ex?.status === 'running';
  $('accept').disabled = $('accept').disabled || running;
  $('execute').disabled = !canExecute();
  $('execute').title = state.plan?.result ? 'Carry the plan out in the simulator (E)' : 'Plan first: Execute carries out the plan';
  $('execute-cancel').disabled = !running;
  $('accept-executed').disabled = !ex?.result;
  $('exec-play').disabled = !ex || running || ex.frames.length === 0;
  $('exec-scrub').disabled = !ex || running || ex.frames.length === 0;
}

function select(id) {
  state.selected = id;
  state.view3d?.select(id);
  const movers = new Set(planTerms().flatMap((t) => [...(t.subjects ?? []), ...(t.members ?? [])]));
  if (id && movers.has(id)) {
    $('ls-object').value = id;
    requestLandscape();
  }
  updateButtons();
  markDirty();
}

// ---------------------------------------------------------------- pointer: drag, resize, pan, zoom

function pixelOf(event) {
  const r = $('table').getBoundingClientRect();
  return [event.clientX - r.left, event.clientY - r.top];
}

function onPointerDown(event) {
  const pixel = pixelOf(event);
  const current = scene();
  const selected = current.objects.find((o) => o.id === state.selected);
  $('table').setPointerCapture(event.pointerId);
  if (selected && !state.plan && onHandle(tableView(), selected, pixel)) {
    state.drag = { kind: 'resize', id: selected.id, base: current, scene: current, moved: false };
    return;
  }
  const centers = displayCenters();
  const hit = hitTest(tableView(), current.objects, pixel, centers);
  if (hit) {
    teach.pick(hit);
    if (state.plan) discardPlan();
    const object = current.objects.find((o) => o.id === hit);
    const world = toWorld(tableView(), pixel);
    const grab = [world[0] - object.position[0], world[1] - object.position[1]];
    state.drag = { kind: 'move', id: hit, base: current, scene: current, grab, moved: false };
    select(hit);
  } else {
    state.drag = { kind: 'pan', last: pixel, moved: false };
    select(null);
  }
}

function onPointerMove(event) {
  const drag = state.drag;
  if (!drag) return;
  const pixel = pixelOf(event);
  if (drag.kind === 'pan') {
    state.view = panBy(tableView(), pixel[0] - drag.last[0], pixel[1] - drag.last[1]);
    drag.last = pixel;
  } else if (drag.kind === 'move') {
    const world = toWorld(tableView(), pixel);
    drag.scene = edit.moveObject(drag.base, drag.id, [world[0] - drag.grab[0], world[1] - drag.grab[1]]);
    drag.moved = true;
    requestLandscape();
  } else if (drag.kind === 'resize') {
    const object = drag.base.objects.find((o) => o.id === drag.id);
    const world = toWorld(tableView(), pixel);
    const size = [2 * Math.abs(world[0] - object.position[0]), 2 * Math.abs(world[1] - object.position[1])];
    drag.scene = edit.resizeObject(drag.base, drag.id, size);
    drag.moved = true;
  }
  updateButtons();
  markDirty();
}

function onPointerUp() {
  const drag = state.drag;
  state.drag = null;
  if (drag && drag.kind !== 'pan' && drag.moved) commit(drag.scene);
  markDirty();
}

function onWheel(event) {
  event.preventDefault();
  state.view = zoomAt(tableView(), pixelOf(event), Math.exp(-event.deltaY * 0.0015));
  markDirty();
}

// ---------------------------------------------------------------- instruction box

let parseTimer = null;

function scheduleParse(delayMs = 150) {
  clearTimeout(parseTimer);
  parseTimer = setTimeout(() => {
    const text = $('instruction').value;
    if (!text.trim()) {
      state.parsed = null;
      state.tree = [];
      renderInstruction();
      return;
    }
    state.parseId = client.send('parse', { text });
  }, delayMs);
}

function renderInstruction() {
  const text = $('instruction').value;
  const parsed = state.parsed && state.parsed.text === text ? state.parsed : null;
  const echo = $('instruction-echo');
  echo.replaceChildren();
  const error = parsed?.error ?? null;
  for (const seg of underline(text, error ? byteSpanToChars(text, error.span) : null)) {
    const span = document.createElement('span');
    span.textContent = seg.text;
    if (seg.error) span.className = 'err';
    echo.appendChild(span);
  }
  $('parse-error').textContent = error ? `${error.kind} error: ${error.message}` : '';
  for (const suggestion of error?.suggestions ?? []) {
    const fix = document.createElement('button');
    fix.className = 'fix';
    fix.textContent = suggestion;
    fix.title = 'use this instead of the underlined words';
    fix.addEventListener('click', () => {
      $('instruction').value = applySuggestion(text, byteSpanToChars(text, error.span), suggestion);
      scheduleParse(0);
    });
    $('parse-error').appendChild(fix);
  }
  const list = $('parse-tree');
  list.replaceChildren();
  for (const pred of state.tree) {
    const li = document.createElement('li');
    const node = document.createElement('span');
    node.className = 'node';
    node.innerHTML = `<span class="role">${pred.detail}</span><span class="concept"></span>`;
    node.querySelector('.concept').textContent = pred.label;
    hoverable(node, pred.ids);
    li.appendChild(node);
    const ul = document.createElement('ul');
    for (const child of pred.children) {
      const cli = document.createElement('li');
      const cnode = document.createElement('span');
      cnode.className = 'node';
      const role = document.createElement('span');
      role.className = 'role';
      role.textContent = `${child.role}:`;
      role.style.color = ROLE_COLORS[child.role];
      const label = document.createElement('span');
      label.textContent = `“${child.label}”`;
      const detail = document.createElement('span');
      detail.className = 'role';
      detail.textContent = ` (${child.detail})`;
      const ids = document.createElement('span');
      ids.className = child.error ? 'bad' : 'ids';
      ids.textContent = child.error ? `✗ ${child.error.message}` : `→ ${child.ids.join(', ')}`;
      cnode.append(role, label, detail, ids);
      hoverable(cnode, child.ids);
      cli.appendChild(cnode);
      ul.appendChild(cli);
    }
    li.appendChild(ul);
    list.appendChild(li);
  }
  updateTermSelect();
  markDirty();
}

function hoverable(el, ids) {
  el.addEventListener('mouseenter', () => {
    state.hoverIds = ids;
    markDirty();
  });
  el.addEventListener('mouseleave', () => {
    state.hoverIds = null;
    markDirty();
  });
}

function onParsed(msg) {
  if (msg.id !== state.parseId) return;
  state.parsed = msg;
  state.tree = buildTree(msg);
  renderInstruction();
  updateObjectSelect();
  requestLandscape();
}

// ---------------------------------------------------------------- planning and replay

function readSettings() {
  const settings = {};
  for (const f of SETTINGS_FIELDS) {
    const v = Number($(`set-${f}`).value);
    settings[f] = ['steps', 'chains', 'seed'].includes(f) ? Math.round(v) : v;
  }
  return settings;
}

function fillSettings(settings) {
  for (const f of SETTINGS_FIELDS) $(`set-${f}`).value = settings[f];
}

// Whether a request about `text` on the tab's scene may go now; if not, the status says why
// (`editingMessage` while an example is being edited).
function mayAskAbout(text, editingMessage) {
  if (!text) {
    setStatus('type an instruction first', true);
    return false;
  }
  if (teach.editing()) {
    setStatus(editingMessage, true);
    return false;
  }
  return true;
}

function startPlan() {
  const text = $('instruction').value.trim();
  if (!mayAskAbout(text, 'plans work on the tab\'s scene: press "Back to scene" first')) return;
  const settings = readSettings();
  const id = client.send('plan', { text, settings });
  if (id === null) {
    setStatus('cannot plan: the server is gone (reconnecting)', true);
    return;
  }
  state.replay.reset();
  // `result` is the server's Plan once done; live frames show the leading chain until the winning
  // chain's full trajectory arrives.
  state.plan = { id, text, settings, terms: [], movable: [], startCenters: edit.centersOf(scene()), result: null, chosen: 0, nLive: 0, liveRound: null, live: null, gotFrames: false };
  arm.planChanged();
  document.body.dataset.plan = 'running';
  setStatus('planning…');
  renderPlanPanel();
  updateButtons();
}

// Plans the instruction again on the server (same settings and seed, so the same frames) and
// downloads the plan as a Rerun recording.
function recordPlan() {
  // The plan shown, with its own settings; else the instruction with the current settings.
  const text = state.plan?.text ?? $('instruction').value.trim();
  const settings = state.plan?.settings ?? readSettings();
  if (!mayAskAbout(text, 'recordings are of the tab\'s scene: press "Back to scene" first')) return;
  withStatus(async () => {
    setStatus('recording…');
    const msg = await client.request('record_plan', { text, settings }, ['recording']);
    return downloadRecording(msg);
  }, (n) => `saved a Rerun recording (${(n / 1024).toFixed(0)} KiB); open it with \`rerun FILE.rrd\``);
}

function discardPlan() {
  if ((state.plan && !state.plan.result) || state.execution?.status === 'running') client.send('cancel');
  clearExecution();
  state.plan = null;
  state.replay = new Replay();
  delete document.body.dataset.plan;
  renderPlanPanel();
  updateButtons();
  markDirty();
  requestLandscape();
}

// ---------------------------------------------------------------- execution

function canExecute() {
  return Boolean(state.plan?.result) && !teach.editing() && state.execution?.status !== 'running';
}

/** The sim frame the table and the 3D view show: the one scrubbed to, else the latest. */
function executionFrame() {
  const ex = state.execution;
  if (!ex?.frames.length) return null;
  return ex.frames[ex.index < 0 ? ex.frames.length - 1 : Math.min(ex.index, ex.frames.length - 1)];
}

function startExecute() {
  if (!canExecute()) return;
  const settings = executeSettings({ loop: $('exec-loop').value, speed: $('exec-speed').value, doneIou: $('exec-iou').value, retryRounds: $('exec-rounds').value });
  const id = client.send('execute', { settings });
  if (id === null) {
    setStatus('cannot execute: the server is gone (reconnecting)', true);
    return;
  }
  // The table shows the execution now, not the plan's replay.
  if (state.replay.playing) state.replay.toggle();
  state.execution = { id, settings, status: 'running', actions: [], goal: null, frames: [], badges: [], rounds: [], result: null, terms: [], index: -1, playing: false, lastTick: 0 };
  document.body.dataset.execution = 'running';
  document.body.dataset.simFrames = '0';
  setStatus(`executing in the simulator at ${settings.speed}×…`);
  open3d();
  renderExecutePanel();
  updateButtons();
  markDirty();
}

function setExecutionStatus(status) {
  state.execution.status = status;
  state.execution.playing = false;
  document.body.dataset.execution = status;
  if (state.view3d) state.view3d.live = false;
  renderExecutePanel();
  updateButtons();
  markDirty();
}

function clearExecution() {
  state.execution = null;
  delete document.body.dataset.execution;
  if (state.view3d) state.view3d.live = false;
  renderExecutePanel();
}

function onExecuteMessage(msg) {
  const ex = state.execution;
  if (!ex || msg.id !== ex.id) return;
  if (msg.type === 'execute_started') {
    ex.actions = msg.actions;
    ex.goal = msg.goal;
    // Draw the table once in full, with the goal's outlines; the frames then slide its boxes.
    state.drawn = null;
    if (state.view3d) state.view3d.live = true;
  } else if (msg.type === 'sim_frame') {
    ex.frames.push(msg);
    document.body.dataset.simFrames = String(ex.frames.length);
    if (state.view3d) state.view3d.live = true;
    $('exec-time').textContent = `${msg.sim_s.toFixed(1)} s simulated`;
    markDirty();
    return;
  } else if (msg.type === 'action_done') {
    ex.badges.push(msg.report);
  } else if (msg.type === 'execution_round') {
    ex.rounds.push(msg);
  } else if (msg.type === 'executed') {
    ex.result = msg.execution;
    ex.terms = msg.terms;
    setExecutionStatus('done');
    setStatus(executionSummary(msg.execution, msg.terms));
    return;
  } else if (msg.type === 'cancelled') {
    setExecutionStatus('cancelled');
    setStatus('execution cancelled: the arm stopped where it was');
    return;
  }
  renderExecutePanel();
  markDirty();
}

function renderExecutePanel() {
  const ex = state.execution;
  const badges = $('exec-badges');
  badges.replaceChildren();
  let round = 1;
  for (const report of ex?.badges ?? []) {
    if (report.round !== round) {
      round = report.round;
      const mark = document.createElement('span');
      mark.className = 'exec-round';
      mark.textContent = `round ${round}:`;
      badges.appendChild(mark);
    }
    const badge = badgeOf(report);
    const el = document.createElement('span');
    el.className = `exec-badge ${badge.kind}${badge.knocked.length ? ' knocked' : ''}`;
    el.dataset.index = String(report.index);
    el.dataset.outcome = report.outcome;
    el.dataset.pick = report.pick;
    el.textContent = badge.label;
    el.title = badge.title;
    badges.appendChild(el);
  }
  $('exec-rounds-info').textContent = (ex?.rounds ?? []).map((r) => `round ${r.round} retries ${r.retries.join(', ')}`).join('; ');
  $('exec-summary').textContent = ex?.result ? executionSummary(ex.result, ex.terms) : (ex ? `${ex.status}…` : '');
  const terms = $('exec-terms');
  terms.replaceChildren();
  const planTermsShown = state.plan?.terms ?? [];
  (ex?.terms ?? []).forEach((t, k) => {
    const li = document.createElement('li');
    const label = planTermsShown[k] ? termLabel(planTermsShown[k]) : t.concept;
    li.append(`${label}: energy ${t.energy.toFixed(3)} (threshold ${t.threshold.toFixed(3)}) `);
    const badge = document.createElement('span');
    badge.className = `badge ${t.holds ? 'ok' : 'bad'}`;
    badge.textContent = t.holds ? 'holds' : (t.off_table.length ? `broken: ${t.off_table.join(', ')} off the table` : 'broken');
    badge.title = t.held_on_plan ? 'it held on the plan' : 'it did not hold on the plan either';
    li.appendChild(badge);
    li.dataset.holds = String(t.holds);
    terms.appendChild(li);
  });
  const n = ex?.frames.length ?? 0;
  $('exec-scrub').max = String(Math.max(0, n - 1));
  $('exec-scrub').value = String(ex ? (ex.index < 0 ? n - 1 : ex.index) : 0);
  $('exec-play').textContent = ex?.playing ? 'Pause' : 'Replay';
}

/** Puts every object where the physics left it (the objects that fell off the table go). */
function acceptExecuted() {
  const ex = state.execution;
  if (!ex?.result) return;
  const next = executedScene(state.history.present, ex.result);
  commit(next);
  setStatus('executed scene accepted into the editor (Ctrl+Z undoes it)');
}

function recordExecution() {
  withStatus(async () => {
    setStatus('recording the execution…');
    const msg = await client.request('record_execution', {}, ['recording']);
    return downloadRecording(msg);
  }, (n) => `saved a Rerun recording of the plan and its execution (${(n / 1024).toFixed(0)} KiB); open it with \`rerun FILE.rrd\``);
}

function downloadRecording(msg) {
  const bytes = Uint8Array.from(atob(msg.rrd_base64), (c) => c.charCodeAt(0));
  const a = document.createElement('a');
  a.href = URL.createObjectURL(new Blob([bytes], { type: 'application/octet-stream' }));
  a.download = msg.file_name;
  a.click();
  URL.revokeObjectURL(a.href);
  return bytes.length;
}

/** Opens the 3D view, loading three.js the first time; without WebGL it says why it is off. */
function open3d() {
  const panel = $('view3d');
  panel.hidden = false;
  $('view3d-toggle').setAttribute('aria-pressed', 'true');
  $('view3d-toggle').textContent = 'Hide 3D';
  if (state.view3d) state.view3d.paused = false;
  if (!state.view3dLoading) {
    state.view3dLoading = (async () => {
      try {
        const module = await import('./view3d.js');
        const problem = module.webglProblem();
        if (problem) throw new Error(problem);
        state.view3d = new module.View3d(panel, { robot: state.robot, onSelect: (id) => select(id) });
        state.view3d.setPath(state.armPath);
        state.view3d.live = state.execution?.status === 'running';
        document.body.dataset.view3d = 'on';
        $('view3d-reset').disabled = false;
        $('view3d-info').textContent = 'UR5e, safety box (yellow), overhead camera (blue); ghosts: the goal';
        markDirty();
      } catch (err) {
        document.body.dataset.view3d = 'off';
        const off = document.createElement('div');
        off.className = 'off';
        off.id = 'view3d-off';
        off.textContent = `The 3D view is off: ${err.message}. Everything else works; the table above follows the execution.`;
        panel.replaceChildren(off);
      }
    })();
  }
  return state.view3dLoading;
}

function close3d() {
  $('view3d').hidden = true;
  $('view3d-toggle').setAttribute('aria-pressed', 'false');
  $('view3d-toggle').textContent = 'Show 3D';
  if (state.view3d) state.view3d.paused = true;
}

/** Applies exactly the plan's goal (`plan.goal`, the settled layout) to the scene. */
function acceptPlan() {
  const plan = state.plan;
  if (!plan?.result || plan.chosen !== plan.result.best_chain) return;
  const centers = goalCenters(plan.result, state.history.present);
  state.plan = null;
  state.replay = new Replay();
  delete document.body.dataset.plan;
  state.history.push(edit.applyCenters(state.history.present, centers));
  renderPlanPanel();
  sceneChanged();
  setStatus('goal accepted into the scene (Ctrl+Z undoes it)');
}

function renderPlanPanel() {
  const plan = state.plan;
  const replay = state.replay;
  $('scrub').max = Math.max(0, replay.length - 1);
  $('scrub').value = replay.index;
  const frame = replay.current;
  const live = plan && !plan.gotFrames && plan.live;
  let label = '–';
  if (live) label = `live: round ${live.round + 1}, step ${live.frame.step} / ${live.n_steps - 1}, chain ${live.chain}`;
  else if (replay.length) label = `step ${frame?.step ?? replay.index} / ${replay.length - 1}`;
  if (showingGoal()) label += ' · goal (settled)';
  else if (showingEnd()) label += ` · chain ${plan.chosen}'s end`;
  $('step-label').textContent = label;
  $('play').textContent = replay.playing ? 'Pause' : 'Play';
  const terms = plan?.terms ?? [];
  const labels = terms.map(termLabel);
  const nSteps = plan ? Math.max(replay.length, live ? live.n_steps : (plan.settings?.steps ?? 0)) : 1;
  drawCurves($('curves'), plan ? seriesOf(replay.frames, labels) : [], replay.index, nSteps);
  const legend = $('legend');
  legend.replaceChildren();
  // The badges are the core's verdicts: the plan's on its goal, else the shown frame's.
  const goal = showingGoal() ? plan.result : null;
  const energies = goal ? goal.terms.map((t) => t.energy) : frame?.term_energies;
  const now = verdictsOf(terms.length, goal ? goal.terms.map((t) => t.satisfied) : frame?.satisfied);
  labels.forEach((label, i) => legend.appendChild(legendItem(SERIES_COLORS[i % SERIES_COLORS.length], label, energies?.[i], now[i])));
  if (plan && (goal || frame)) legend.appendChild(legendItem('#ffffff', 'total (terms floored + priors)', goal ? goal.total : frame.total, undefined));
  renderChains();
  renderActions();
}

/** The plan's outcome: what moved, and its pick-and-place actions in order. */
function renderActions() {
  const list = $('actions');
  list.replaceChildren();
  const result = state.plan?.result;
  $('plan-moved').textContent = result
    ? `moved: ${result.moved.join(', ') || 'nothing'}${result.actions.length ? `; ${result.actions.length} pick-and-place action${result.actions.length === 1 ? '' : 's'}:` : ''}`
    : '';
  if (!result) return;
  actionLines(result).forEach((line, k) => {
    const li = document.createElement('li');
    li.textContent = line;
    li.dataset.pick = result.actions[k].pick;
    if (result.actions[k].temporary) li.className = 'temporary';
    list.appendChild(li);
  });
}

function legendItem(color, label, energy, verdict) {
  const li = document.createElement('li');
  const swatch = document.createElement('span');
  swatch.className = 'swatch';
  swatch.style.background = color;
  const text = document.createElement('span');
  text.textContent = `${label}  ${typeof energy === 'number' ? energy.toFixed(3) : ''}`;
  li.append(swatch, text);
  if (verdict !== undefined) {
    const badge = document.createElement('span');
    badge.className = `badge ${verdict === true ? 'ok' : verdict === false ? 'bad' : 'unknown'}`;
    badge.textContent = verdict === true ? 'satisfied' : verdict === false ? 'violated' : 'no threshold';
    li.appendChild(badge);
  }
  return li;
}

function renderChains() {
  const box = $('chains');
  box.replaceChildren();
  const plan = state.plan;
  if (!plan?.result) return;
  const current = scene();
  const ws = current.workspace;
  const w = 96;
  const h = 48;
  const view = fitView(ws, w, h, 2);
  plan.result.chains.forEach((chain, k) => {
    const div = document.createElement('div');
    div.className = `chain${k === plan.chosen ? ' chosen' : ''}`;
    div.dataset.chain = k;
    const svg = svgEl('svg', { viewBox: `0 0 ${w} ${h}` }, div);
    const r = workspaceRect(view, ws);
    svgEl('rect', { x: r.left, y: r.top, width: r.width, height: r.height, fill: '#20252e' }, svg);
    current.objects.forEach((o, i) => {
      const b = screenRect(view, footprint(o, chain.centers[i]));
      svgEl('rect', { x: b.left, y: b.top, width: Math.max(1, b.width), height: Math.max(1, b.height), fill: css(colorOf(o)) }, svg);
    });
    const caption = document.createElement('div');
    caption.textContent = `${k === plan.result.best_chain ? '★ ' : ''}chain ${k} · E ${chain.total.toFixed(2)}`;
    div.appendChild(caption);
    div.addEventListener('click', () => {
      plan.chosen = k;
      state.replay.seek(state.replay.length - 1);
      updateButtons();
      renderPlanPanel();
      markDirty();
      requestLandscape();
    });
    box.appendChild(div);
  });
}

function onPlanMessage(msg) {
  const plan = state.plan;
  if (!plan || msg.id !== plan.id) return;
  if (msg.type === 'plan_started') {
    plan.terms = msg.terms;
    plan.movable = msg.movable;
    updateTermSelect();
    updateObjectSelect();
  } else if (msg.type === 'live_frame') {
    // While the sampler runs: the leading chain of the current batch, a few dozen times a second.
    if (plan.gotFrames) return;
    if (msg.round !== plan.liveRound) {
      state.replay.reset();
      plan.liveRound = msg.round;
    }
    plan.live = msg;
    plan.nLive += 1;
    document.body.dataset.liveFrames = String(plan.nLive);
    state.replay.append([msg.frame]);
    requestLandscape();
  } else if (msg.type === 'frames') {
    // The sampler is done: the winning chain's every step replaces the live view.
    if (!plan.gotFrames) {
      plan.gotFrames = true;
      state.replay.reset();
    }
    state.replay.append(msg.frames);
    requestLandscape();
  } else if (msg.type === 'plan_done') {
    plan.result = msg.plan;
    plan.chosen = msg.plan.best_chain;
    state.replay.finish(true);
    document.body.dataset.plan = 'done';
    const ok = msg.plan.terms.filter((t) => t.satisfied).length;
    setStatus(`plan done: ${msg.n_frames} frames, ${ok}/${msg.plan.terms.length} terms satisfied, moved ${msg.plan.moved.join(', ') || 'nothing'}`);
    updateButtons();
  } else if (msg.type === 'cancelled') {
    setStatus('plan cancelled');
    state.plan = null;
    delete document.body.dataset.plan;
    updateButtons();
  }
  renderPlanPanel();
  markDirty();
}

// ---------------------------------------------------------------- landscape

function updateObjectSelect() {
  const select = $('ls-object');
  const previous = select.value;
  select.replaceChildren();
  const movers = new Set(state.plan?.movable ?? []);
  for (const t of planTerms()) for (const id of [...(t.subjects ?? []), ...(t.members ?? [])]) movers.add(id);
  for (const o of scene().objects) {
    const opt = document.createElement('option');
    opt.value = o.id;
    opt.textContent = `${o.id} ${o.color} ${o.category}${movers.has(o.id) ? ' •' : ''}`;
    select.appendChild(opt);
  }
  const ids = scene().objects.map((o) => o.id);
  select.value = ids.includes(previous) && previous ? previous : ([...movers][0] ?? ids[0] ?? '');
}

function updateTermSelect() {
  const select = $('ls-term');
  const previous = select.value;
  select.replaceChildren();
  const total = document.createElement('option');
  total.value = '';
  total.textContent = 'total';
  select.appendChild(total);
  planTerms().forEach((t, i) => {
    const opt = document.createElement('option');
    opt.value = String(i);
    opt.textContent = termLabel(t);
    select.appendChild(opt);
  });
  select.value = [...select.options].some((o) => o.value === previous) ? previous : '';
}

function requestLandscape() {
  if (!$('ls-show').checked || !state.history) return;
  if (teach.editing()) {
    teach.requestLandscape();
    return;
  }
  const text = (state.plan?.text ?? $('instruction').value).trim();
  const object = $('ls-object').value;
  if (!text || !object || (state.parsed && state.parsed.error && !state.plan)) return;
  if (state.lsInFlight) {
    state.lsPending = true;
    return;
  }
  const term = $('ls-term').value === '' ? null : Number($('ls-term').value);
  const step = state.plan && state.replay.current ? state.replay.index : null;
  state.lsInFlight = client.send('landscape', { text, object, term, centers: displayCenters(), step });
}

function landscapeSettled(id) {
  return settleLandscape(state, id, requestLandscape);
}

function onLandscape(msg) {
  if (!landscapeSettled(msg.id) || teach.editing()) return;
  showLandscape(msg);
}

/** Draws a `landscape` reply under the objects; `info` overrides the line under the scale. */
function showLandscape(msg, info = null) {
  state.landscape = msg;
  const n = msg.cells;
  const canvas = document.createElement('canvas');
  canvas.width = n;
  canvas.height = n;
  canvas.getContext('2d').putImageData(new ImageData(heatmapPixels(msg), n, n), 0, 0);
  state.landscapeImage = canvas.toDataURL();
  $('ls-min').textContent = msg.range[0].toPrecision(3);
  $('ls-max').textContent = msg.range[1].toPrecision(3);
  $('ls-info').textContent = info ?? `${msg.object}, ${msg.term === null ? 'total' : `term ${msg.term}`}${msg.step !== null ? `, iteration ${msg.step}` : ''} (log scale)`;
  state.nLandscapes += 1;
  document.body.dataset.landscapes = String(state.nLandscapes);
  document.body.dataset.landscapeSum = String(msg.energy.reduce((a, b) => a + b, 0));
  markDirty();
}

function clearLandscape() {
  state.landscape = null;
  state.landscapeImage = null;
  $('ls-info').textContent = '';
  markDirty();
}

function drawScaleBar() {
  const c = $('ls-scale');
  const ctx = c.getContext('2d');
  for (let x = 0; x < c.width; x++) {
    ctx.fillStyle = css(heatColor(x / (c.width - 1)));
    ctx.fillRect(x, 0, 1, c.height);
  }
}

// ---------------------------------------------------------------- scenes

async function refreshSceneList(names = null) {
  const list = names ?? (await client.request('list_scenes', {}, ['scenes'])).names;
  const select = $('scene-list');
  select.replaceChildren();
  for (const name of list) {
    const opt = document.createElement('option');
    opt.value = name;
    opt.textContent = name;
    select.appendChild(opt);
  }
}

async function withStatus(action, done) {
  try {
    const result = await action();
    if (done) setStatus(done(result));
  } catch (err) {
    setStatus(err.message, true);
  }
}

function bindSceneControls() {
  $('scene-open').onclick = () =>
    withStatus(async () => {
      const name = $('scene-list').value;
      const msg = await client.request('open_scene', { name }, ['scene']);
      teach.closeExample();
      discardPlan();
      state.history.push(msg.scene);
      state.view = null;
      $('scene-name').value = name;
      sceneChanged({ send: false });
      return name;
    }, (name) => `opened ${name}`);
  $('scene-save').onclick = () =>
    withStatus(async () => {
      if (teach.editing()) throw new Error('an example is open: press "Back to scene" to save the scene');
      const name = $('scene-name').value.trim();
      const msg = await client.request('save_scene', { name, scene: state.history.present }, ['saved']);
      await refreshSceneList();
      return msg.name;
    }, (name) => `saved ${name}`);
  $('scene-download').onclick = () => {
    const blob = new Blob([JSON.stringify(state.history.present, null, 2)], { type: 'application/json' });
    const a = document.createElement('a');
    a.href = URL.createObjectURL(blob);
    a.download = `${$('scene-name').value.trim() || 'scene'}.scene.json`;
    a.click();
    URL.revokeObjectURL(a.href);
  };
  $('scene-upload').onchange = (event) => {
    const file = event.target.files[0];
    event.target.value = '';
    if (!file) return;
    withStatus(async () => {
      let value;
      try {
        value = JSON.parse(await file.text());
      } catch (err) {
        throw new Error(`${file.name} is not JSON: ${err.message}`);
      }
      const msg = await client.request('set_scene', { scene: value }, ['scene']);
      teach.closeExample();
      discardPlan();
      state.history.push(msg.scene);
      state.view = null;
      sceneChanged({ send: false });
      return file.name;
    }, (name) => `uploaded ${name}`);
  };
  $('scene-random').onclick = () =>
    withStatus(async () => {
      const msg = await client.request('random_scene', { suite: $('suite-list').value, seed: Number($('random-seed').value) || 0 }, ['scene']);
      teach.closeExample();
      discardPlan();
      state.history.push(msg.scene);
      state.view = null;
      if (msg.instruction) $('instruction').value = msg.instruction;
      sceneChanged({ send: false });
      return $('suite-list').value;
    }, (suite) => `random ${suite} scene`);
}

// ---------------------------------------------------------------- keyboard and buttons

function undo() {
  discardPlan();
  state.history.undo();
  sceneChanged();
}

function redo() {
  discardPlan();
  state.history.redo();
  sceneChanged();
}

function deleteSelected() {
  if (state.selected) commit(edit.deleteObject(state.history.present, state.selected));
}

function onKeyDown(event) {
  const target = event.target;
  const inInstruction = target === $('instruction');
  const typing = !inInstruction && (target.tagName === 'INPUT' || target.tagName === 'SELECT' || target.tagName === 'TEXTAREA');
  const mod = event.ctrlKey || event.metaKey;
  if (event.key === 'Enter' && !typing && target.tagName !== 'BUTTON') {
    event.preventDefault();
    startPlan();
    return;
  }
  if (event.key === 'Escape') {
    // Stops what runs: a plan, a landscape, an execution (the arm stops where it is).
    client.send('cancel');
    return;
  }
  if (typing || inInstruction) return;
  if (!mod && (event.key === 'e' || event.key === 'E')) {
    event.preventDefault();
    startExecute();
  } else if (mod && (event.key === 'z' || event.key === 'Z')) {
    event.preventDefault();
    if (event.shiftKey) redo();
    else undo();
  } else if (mod && event.key === 'y') {
    event.preventDefault();
    redo();
  } else if (event.key === ' ') {
    event.preventDefault();
    state.replay.toggle();
    renderPlanPanel();
  } else if (event.key === 'ArrowRight' || event.key === 'ArrowLeft') {
    event.preventDefault();
    state.replay.step(event.key === 'ArrowRight' ? 1 : -1);
    afterReplayMove();
  } else if (event.key === 'Delete' || event.key === 'Backspace') {
    event.preventDefault();
    deleteSelected();
  }
}

function afterReplayMove() {
  renderPlanPanel();
  markDirty();
  requestLandscape();
}

function bindControls() {
  const svg = $('table');
  svg.addEventListener('pointerdown', onPointerDown);
  svg.addEventListener('pointermove', onPointerMove);
  svg.addEventListener('pointerup', onPointerUp);
  svg.addEventListener('pointercancel', onPointerUp);
  svg.addEventListener('wheel', onWheel, { passive: false });
  // The table's size changes with the window and when the 3D view opens or closes: fit again.
  new ResizeObserver(() => {
    state.view = null;
    markDirty();
  }).observe($('table-wrap'));
  document.addEventListener('keydown', onKeyDown);
  $('instruction').addEventListener('input', () => {
    renderInstruction();
    scheduleParse();
  });
  $('undo').onclick = undo;
  $('redo').onclick = redo;
  $('obj-add').onclick = () => {
    const size = ['new-sx', 'new-sy', 'new-sz'].map((id) => Math.max(0.01, Number($(id).value) || 0.05));
    const category = $('new-category').value.trim() || 'cube';
    const color = $('new-color').value.trim() || 'gray';
    const { scene: next, id } = edit.addObject(state.history.present, { category, color, size });
    commit(next);
    select(id);
  };
  $('obj-duplicate').onclick = () => {
    if (!state.selected) return;
    const { scene: next, id } = edit.duplicateObject(state.history.present, state.selected);
    commit(next);
    select(id);
  };
  $('obj-delete').onclick = deleteSelected;
  $('view-reset').onclick = () => {
    state.view = null;
    markDirty();
  };
  $('plan').onclick = startPlan;
  $('record').onclick = () => (state.execution?.result ? recordExecution() : recordPlan());
  $('execute').onclick = startExecute;
  $('execute-cancel').onclick = () => client.send('cancel');
  $('accept-executed').onclick = acceptExecuted;
  $('view3d-toggle').onclick = () => ($('view3d').hidden ? open3d() : close3d());
  $('view3d-reset').onclick = () => state.view3d?.resetCamera();
  const speeds = $('exec-speed');
  for (const v of SPEEDS) {
    const opt = document.createElement('option');
    opt.value = String(v);
    opt.textContent = `${v}×`;
    opt.selected = v === 1;
    speeds.appendChild(opt);
  }
  const showClosed = () => { $('exec-closed-settings').hidden = $('exec-loop').value !== 'closed'; };
  $('exec-loop').addEventListener('change', showClosed);
  showClosed();
  $('exec-play').onclick = () => {
    const ex = state.execution;
    if (!ex?.frames.length) return;
    if (!ex.playing && (ex.index < 0 || ex.index >= ex.frames.length - 1)) ex.index = 0;
    ex.playing = !ex.playing;
    if (state.view3d) state.view3d.live = ex.playing;
    renderExecutePanel();
  };
  $('exec-scrub').addEventListener('input', () => {
    const ex = state.execution;
    if (!ex) return;
    ex.playing = false;
    ex.index = Number($('exec-scrub').value);
    const f = executionFrame();
    if (f) $('exec-time').textContent = `${f.sim_s.toFixed(1)} s simulated`;
    renderExecutePanel();
    markDirty();
  });
  $('cancel').onclick = () => {
    client.send('cancel');
  };
  $('play').onclick = () => {
    state.replay.toggle();
    renderPlanPanel();
  };
  $('step-back').onclick = () => {
    state.replay.step(-1);
    afterReplayMove();
  };
  $('step-fwd').onclick = () => {
    state.replay.step(1);
    afterReplayMove();
  };
  $('scrub').addEventListener('input', () => {
    state.replay.seek(Number($('scrub').value));
    afterReplayMove();
  });
  $('accept').onclick = acceptPlan;
  $('discard').onclick = discardPlan;
  $('settings-reset').onclick = () => state.defaults && fillSettings(state.defaults);
  for (const id of ['ls-show', 'ls-object', 'ls-term', 'ls-arrows']) {
    $(id).addEventListener('change', () => {
      markDirty();
      requestLandscape();
    });
  }
  bindSceneControls();
}

// ---------------------------------------------------------------- animation loop

function frame(now) {
  const ex = state.execution;
  if (ex?.playing && now - ex.lastTick >= 1000 / 30) {
    ex.lastTick = now;
    ex.index = Math.min(ex.frames.length - 1, Math.max(0, ex.index) + 1);
    if (ex.index >= ex.frames.length - 1) {
      ex.playing = false;
      if (state.view3d) state.view3d.live = false;
    }
    const f = executionFrame();
    if (f) $('exec-time').textContent = `${f.sim_s.toFixed(1)} s simulated`;
    renderExecutePanel();
    markDirty();
  }
  if (state.replay.playing) {
    state.replay.tick(framesPerTick(state.replay.length));
    renderPlanPanel();
    requestLandscape();
    markDirty();
  }
  // While the arm moves, the table's boxes slide to each frame's centres (redrawing the whole SVG
  // at the frame rate would take the machine from the 3D view); the 3D view follows every frame.
  const moving = state.execution?.status === 'running' || state.execution?.playing;
  if (state.dirty && state.history) {
    if (moving && state.drawn) moveTable(displayCenters());
    else render();
  }
  requestAnimationFrame(frame);
}

// ---------------------------------------------------------------- start

async function start() {
  bindControls();
  drawScaleBar();
  client.on('welcome', (msg) => {
    const folder = `the scenes folder is ${msg.scenes_folder} (srem serve --scenes DIR; without it, scenes/ of the directory the server was started in)`;
    $('scene-list').title = folder;
    $('scenes-folder').textContent = `in ${msg.scenes_folder}`;
    $('scenes-folder').title = folder;
    refreshSceneList(msg.scenes);
    if (state.history) {
      // A reconnect: the new connection starts from the default scene; the page's own goes back.
      client.send('set_scene', { scene: state.history.present });
      setStatus('reconnected to the server');
      document.body.dataset.reconnects = String(Number(document.body.dataset.reconnects ?? 0) + 1);
      scheduleParse(0);
      return;
    }
    state.history = new History(msg.scene);
    state.robot = msg.robot;
    arm.welcome(msg.arm ?? null);
    state.defaults = msg.settings;
    fillSettings(msg.settings);
    const suites = $('suite-list');
    suites.replaceChildren();
    for (const s of msg.suites) {
      const opt = document.createElement('option');
      opt.value = s;
      opt.textContent = s;
      suites.appendChild(opt);
    }
    $('scene-random').disabled = msg.suites.length === 0;
    const untrained = msg.concepts.filter((c) => !c.trained).map((c) => c.name);
    setStatus(`${msg.concepts.length} concepts${untrained.length ? `; not trained yet: ${untrained.join(', ')}` : ''}`, false);
    sceneChanged({ send: false });
    renderPlanPanel();
    document.body.dataset.ready = '1';
  });
  client.on('parsed', onParsed);
  for (const t of ['plan_started', 'live_frame', 'frames', 'plan_done', 'cancelled']) client.on(t, onPlanMessage);
  client.on('cancelled', (msg) => landscapeSettled(msg.id));
  for (const t of ['execute_started', 'sim_frame', 'action_done', 'execution_round', 'executed', 'cancelled']) client.on(t, onExecuteMessage);
  client.on('landscape', onLandscape);
  client.on('error', (msg) => {
    if (landscapeSettled(msg.id)) {
      $('ls-info').textContent = msg.error.message;
      return;
    }
    if (state.execution && msg.id === state.execution.id) {
      setExecutionStatus('failed');
      setStatus(`execution failed: ${msg.error.message}`, true);
      return;
    }
    if (state.plan && msg.id === state.plan.id) {
      state.plan = null;
      delete document.body.dataset.plan;
      renderPlanPanel();
      updateButtons();
    }
    setStatus(msg.error.message, true);
  });
  client.on('closed', () => {
    document.body.dataset.connection = 'closed';
    // A plan still running died with the connection.
    if (state.plan && !state.plan.result) {
      state.plan = null;
      state.replay = new Replay();
      delete document.body.dataset.plan;
      renderPlanPanel();
      updateButtons();
    }
    if (state.execution?.status === 'running') setExecutionStatus('failed');
    state.lsInFlight = null;
    state.lsPending = false;
    setStatus('the server is gone; reconnecting…', true);
  });
  client.on('open', () => {
    document.body.dataset.connection = 'open';
  });
  try {
    await client.connect();
  } catch (err) {
    setStatus(`${err.message}; retrying…`, true);
  }
  requestAnimationFrame(frame);
}

window.srem = { state, teach, camera, arm };
start();
