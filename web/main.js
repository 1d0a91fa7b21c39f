// The workbench page: creates the WebSocket client and the panels (each owns its part of the
// page's state and its messages; ARCHITECTURE.md lists them) and wires them to each other. Here
// are only the hooks between them, the welcome, the errors' routing, the keyboard's actions and
// the animation loop.

import { Client } from './client.js';
import { rolesOf } from './tree.js';
import { shownCenters, ghostGoal } from './table.js';
import { shortcutOf } from './keys.js';
import { createStatusBar, conceptsLine } from './status-bar.js';
import { createTeachPanel } from './teach-panel.js';
import { createCameraPanel } from './camera-panel.js';
import { createPlanWarningPanel } from './plan-warning.js';
import { createArmPanel } from './arm-panel.js';
import { createTablePanel } from './table-panel.js';
import { createSceneEditor } from './scene-editor.js';
import { createInstructionPanel } from './instruction-panel.js';
import { createPlanPanel } from './plan-panel.js';
import { createLandscapePanel } from './landscape-panel.js';
import { createExecutionPanel } from './execution-panel.js';
import { createView3dPanel } from './view3d-panel.js';
import { createSceneFiles } from './scene-files.js';
import { createRecorder } from './record.js';
import { $ } from './dom.js';

const client = new Client(`${location.protocol === 'https:' ? 'wss' : 'ws'}://${location.host}/ws`);
const status = createStatusBar(client, {
  // A message is about the scene shown, the plan and the execution: it holds while they are the same.
  key: () => [editing() ? 'example' : editor.history?.present, plan.plan, execution.execution],
  facts: () => ({
    editing: editing(),
    plan: plan.plan && {
      running: !plan.plan.result,
      terms: plan.plan.result?.terms.length ?? 0,
      satisfied: plan.plan.result?.terms.filter((t) => t.satisfied).length ?? 0,
      moved: plan.plan.result?.moved ?? [],
    },
    execution: execution.execution && { status: execution.execution.status },
    objects: editor.history?.present.objects.length ?? 0,
  }),
});
const setStatus = status.set;
const markDirty = () => table.markDirty();
const scene = () => table.scene();
const present = () => editor.history.present;
const editing = () => teach.editing();
const planDone = () => Boolean(plan.plan?.result);
const instructionText = () => instruction.text();

/** Where the table (and the 3D view) shows the objects now. */
function centers() {
  return shownCenters({ frame: execution.frame(), plan: plan.plan, replay: plan.replay, scene: scene() });
}

/** Every button whose state follows the scene, the plan or the execution. */
function updateButtons() {
  editor.updateButtons();
  plan.updateButtons();
  execution.updateButtons();
}

// While it edits an example, the table shows that example's History and the tab's waits aside.
const teach = createTeachPanel(client, {
  scene,
  getHistory: () => editor.history,
  setHistory: (history) => editor.setHistory(history),
  markDirty,
  reparse: () => instruction.schedule(0),
  showLandscape: (msg, info) => landscape.show(msg, info),
  clearLandscape: () => landscape.clear(),
  setStatus,
});

createPlanWarningPanel(client);

const camera = createCameraPanel(client, {
  usePerceived: (perceived) => {
    if (editing()) {
      setStatus('the camera looks at the tab\'s scene: press "Back to scene" first', true);
      return;
    }
    editor.commit(perceived);
    setStatus('the scene is now what the camera saw (Ctrl+Z undoes it): plan on it');
  },
  present: () => present(),
  setStatus,
});

const arm = createArmPanel(client, {
  planDone: () => planDone() && !editing(),
  setPath: (points) => {
    table.setArmPath(points);
    view3d.setPath(points);
  },
  acceptScene: (next) => {
    editor.commit(next);
    setStatus('the arm\'s scene is now the editor\'s (Ctrl+Z undoes it)');
  },
  setStatus,
});

const table = createTablePanel({
  present,
  selected: () => editor.selected,
  select: (id) => editor.select(id),
  commit: (next) => editor.commit(next),
  centers,
  roles: () => (editing() ? teach.roles() : rolesOf(instruction.tree)),
  ghosts: () => plan.ghosts(),
  planShown: () => Boolean(plan.plan),
  executionGoal: () => execution.execution?.goal,
  drawUnder: (svg, view) => landscape.drawUnder(svg, view),
  drawOver: (svg, view) => landscape.drawOver(svg, view),
  grab: (id) => {
    teach.pick(id);
    if (plan.plan) plan.discard();
  },
  dragged: () => landscape.request(),
  edited: updateButtons,
  drawn: (current, shown) => view3d.follow(current, shown),
});

const editor = createSceneEditor(client, {
  scene,
  editing,
  closeExample: () => teach.closeExample(),
  discardPlan: () => plan.discard(),
  forgetView: () => table.forgetView(),
  changed: () => {
    teach.sceneEdited();
    camera.sceneChanged();
    arm.planChanged();
    updateButtons();
    landscape.updateObjectSelect();
    instruction.schedule(0);
    markDirty();
  },
  selected: (id) => {
    view3d.select(id);
    landscape.follow(id);
    markDirty();
  },
  updateButtons,
});

const instruction = createInstructionPanel(client, {
  setHover: (ids) => table.setHover(ids),
  rendered: () => {
    landscape.updateTermSelect();
    markDirty();
  },
  parsed: () => {
    landscape.updateObjectSelect();
    landscape.request();
  },
});

const plan = createPlanPanel(client, {
  scene,
  present,
  instructionText,
  parsedTerms: () => instruction.parsed?.terms ?? [],
  editing,
  setStatus,
  markDirty,
  markMoved: () => table.markMoved(),
  requestLandscape: () => landscape.request(),
  termsChanged: () => {
    landscape.updateTermSelect();
    landscape.updateObjectSelect();
  },
  planChanged: () => arm.planChanged(),
  updateButtons,
  clearExecution: () => execution.clear(),
  executionRunning: () => execution.running(),
  planReplaced: () => execution.planReplaced(),
  accept: (next) => editor.push(next),
});

const landscape = createLandscapePanel(client, {
  ready: () => Boolean(editor.history),
  scene,
  editing,
  teachRequest: () => teach.requestLandscape(),
  plan: () => plan.plan,
  replay: () => plan.replay,
  instructionText,
  parsed: () => instruction.parsed,
  terms: () => plan.terms(),
  centers,
  markDirty,
});

const execution = createExecutionPanel(client, {
  planDone,
  plan: () => plan.plan,
  editing,
  pauseReplay: () => plan.pause(),
  open3d: () => view3d.open(),
  setLive: (live) => view3d.setLive(live),
  forgetDrawn: () => table.forgetDrawn(),
  markDirty,
  updateButtons,
  setStatus,
  present,
  commit: (next) => editor.commit(next),
});

const view3d = createView3dPanel({
  armPath: () => table.armPath(),
  running: () => execution.running(),
  frame: () => execution.frame(),
  goal: (current) => ghostGoal(execution.execution, plan.plan, current),
  selected: () => editor.selected,
  select: (id) => editor.select(id),
  markDirty,
});

const files = createSceneFiles(client, {
  present,
  editing,
  load: (next, before) => editor.load(next, before),
  setInstruction: (text) => instruction.setText(text),
  withStatus: status.withStatus,
});

createRecorder(client, {
  executed: () => Boolean(execution.execution?.result),
  toRecord: () => plan.toRecord(),
  setStatus,
  withStatus: status.withStatus,
});

client.on('welcome', (msg) => {
  files.welcome(msg);
  if (editor.history) {
    // A reconnect: the new connection starts from the default scene; the page's own goes back.
    client.send('set_scene', { scene: present() });
    status.reconnected();
    instruction.schedule(0);
    return;
  }
  editor.start(msg.scene);
  view3d.welcome(msg.robot);
  arm.welcome(msg.arm ?? null);
  plan.welcome(msg.settings);
  files.suites(msg.suites);
  setStatus(conceptsLine(msg.concepts), false);
  editor.sceneChanged({ send: false });
  plan.render();
  document.body.dataset.ready = '1';
});

// An error answers the landscape in flight, the execution or the plan; any shows in the status
// line but the landscape's (under its scale).
client.on('error', (msg) => {
  if (landscape.onError(msg) || execution.onError(msg)) return;
  plan.onError(msg);
  setStatus(msg.error.human ?? msg.error.message, true);
});

const SHORTCUTS = {
  plan: () => plan.start(),
  cancel: () => plan.cancel(),
  execute: () => execution.start(),
  undo: () => editor.undo(),
  redo: () => editor.redo(),
  play: () => plan.togglePlay(),
  'step-forward': () => plan.step(1),
  'step-back': () => plan.step(-1),
  delete: () => editor.deleteSelected(),
};
document.addEventListener('keydown', (event) => {
  const shortcut = shortcutOf(event, { tagName: event.target.tagName, inInstruction: event.target === $('instruction') });
  if (shortcut?.preventDefault) event.preventDefault();
  if (shortcut) SHORTCUTS[shortcut.action]();
});

function frame(now) {
  execution.tick(now);
  plan.tick(now);
  // While the arm moves, the table's boxes slide to each frame's centres (redrawing the whole SVG
  // at the frame rate would take the machine from the 3D view); the 3D view follows every frame.
  if (editor.history) table.redraw(execution.moving());
  requestAnimationFrame(frame);
}

// What the browser test reads of the page's state, each from the panel that owns it.
const state = {
  get history() { return editor.history; },
  get selected() { return editor.selected; },
  get parsed() { return instruction.parsed; },
  get plan() { return plan.plan; },
  get replay() { return plan.replay; },
  get landscape() { return landscape.landscape; },
  get execution() { return execution.execution; },
  get view3d() { return view3d.view; },
};
window.srem = { state, teach, camera, arm };

client
  .connect()
  .catch((err) => setStatus(`${err.message}; retrying…`, true))
  .then(() => requestAnimationFrame(frame));
