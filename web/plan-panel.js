// The Plan panel: the sampler's settings, a plan of the instruction on the tab's scene (`plan`,
// its live frames, the winning chain's frames and the result), its replay (play, step, scrub), the
// energy curves with the core's verdicts as badges, the chains' end layouts to pick from, the
// pick-and-place actions, and Accept (the plan's goal into the scene) or Discard. Messages only
// change the run; the panel draws in `tick`, at most once an animation frame, and draws the chains
// and the actions only when they change, so a plan of 2000 steps costs a frame no more than one
// of 20.

import { Replay, REPLAY_SPEEDS, speedLabel, verdictsOf, goalCenters, actionLines, termLabel } from './replay.js';
import { SETTINGS_FIELDS, settingsOf, askRefusal, newPlan, applyPlanMessage, doneLine, showingGoal, stepLabel, curveSteps, movedLine, verdictBadge, chainCaption } from './plan.js';
import * as edit from './edit.js';
import { fitView, footprint, screenRect, workspaceRect } from './view.js';
import { colorOf, css } from './colors.js';
import { CurveTrace, drawTrace, drawCursor, SERIES_COLORS } from './plot.js';
import { $, svgEl, setOptions } from './dom.js';

/** While frames stream or play, the landscape follows them at most this often. */
const LANDSCAPE_EVERY_MS = 1000;

/**
 * Wires the panel. `hooks` are the page's: scene() (as drawn), present() (the editor's),
 * instructionText(), parsedTerms() (the instruction's terms), editing(), setStatus(text,
 * isError), markDirty(), markMoved() (only the centres shown changed), requestLandscape(),
 * termsChanged() (the landscape's selects follow), planChanged() (the Arm panel follows),
 * updateButtons() (all of the page's), clearExecution(), executionRunning(), planReplaced() (a
 * new plan starts: the Execute panel lets go of the run of the plan before), accept(scene) (the
 * goal as a new scene version, the plan already gone).
 */
export function createPlanPanel(client, hooks) {
  let plan = null;
  let replay = newReplay();
  let defaults = null;
  // What is drawn needs drawing again (the next animation frame does it), and the landscape
  // should follow the frame shown.
  let dirty = true;
  let frameMoved = false;
  let landscapeAskedMs = -Infinity;
  // The curves: the trace of the replay's frames (`traced.count` of them, of that replay's
  // `traced.generation`), drawn once per change into `curvesImage`, then the cursor over it.
  const trace = new CurveTrace($('curves').width);
  let traced = { replay: null, generation: -1, count: 0 };
  const curvesImage = document.createElement('canvas');
  curvesImage.width = $('curves').width;
  curvesImage.height = $('curves').height;
  let drawnVersion = -1;
  // The plan and chain whose thumbnails and actions are drawn.
  let chainsKey = null;

  /** A fresh replay at the speed the control shows. */
  function newReplay() {
    const r = new Replay();
    r.setSpeed($('replay-speed').value);
    return r;
  }

  function changed() {
    dirty = true;
  }

  /** Whether a request about `text` may go now; if not, the status says why. */
  function mayAskAbout(text, editingMessage) {
    const why = askRefusal(text, hooks.editing(), editingMessage);
    if (why) hooks.setStatus(why, true);
    return !why;
  }

  function readSettings() {
    return settingsOf(Object.fromEntries(SETTINGS_FIELDS.map((f) => [f, $(`set-${f}`).value])));
  }

  function fillSettings(settings) {
    for (const f of SETTINGS_FIELDS) $(`set-${f}`).value = settings[f];
  }

  function start() {
    const text = hooks.instructionText().trim();
    if (!mayAskAbout(text, 'plans work on the tab\'s scene: press "Back to scene" first')) return;
    const settings = readSettings();
    const id = client.send('plan', { text, settings });
    if (id === null) {
      hooks.setStatus('cannot plan: the server is gone (reconnecting)', true);
      return;
    }
    hooks.planReplaced();
    replay.reset();
    plan = newPlan(id, text, settings, edit.centersOf(hooks.scene()));
    hooks.planChanged();
    document.body.dataset.plan = 'running';
    hooks.setStatus('planning…');
    render();
    hooks.updateButtons();
  }

  /** Drops the plan (`fresh`: its replay too), with no word to the server. */
  function drop(fresh) {
    plan = null;
    if (fresh) replay = newReplay();
    delete document.body.dataset.plan;
  }

  /** Cancel: the server stops the tab's jobs (the sampler within a step); a running plan is
   *  shown cancelled at once, and nothing more of it is taken (its request id is no longer the
   *  plan's), so the page answers the click in the same frame whatever the sampler is doing. */
  function cancel() {
    client.send('cancel');
    if (!plan || plan.result) return;
    // Dropped first: the message is about the page as the cancel leaves it.
    drop(false);
    hooks.setStatus('plan cancelled');
    render();
    hooks.updateButtons();
    hooks.markDirty();
  }

  function discard() {
    if ((plan && !plan.result) || hooks.executionRunning()) client.send('cancel');
    hooks.clearExecution();
    drop(true);
    render();
    hooks.updateButtons();
    hooks.markDirty();
    hooks.requestLandscape();
  }

  /** Applies exactly the plan's goal (`plan.goal`, the settled layout) to the scene. */
  function accept() {
    if (!plan?.result || plan.chosen !== plan.result.best_chain) return;
    const centers = goalCenters(plan.result, hooks.present());
    drop(true);
    const next = edit.applyCenters(hooks.present(), centers);
    render();
    hooks.accept(next);
    hooks.setStatus('goal accepted into the scene (Ctrl+Z undoes it)');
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
      const { kind, text: said } = verdictBadge(verdict);
      const badge = document.createElement('span');
      badge.className = `badge ${kind}`;
      badge.textContent = said;
      li.appendChild(badge);
    }
    return li;
  }

  /** Brings the trace up to the replay: the frames added since, or all of them after a reset. */
  function updateTrace(nTerms) {
    const nSteps = curveSteps(plan, replay);
    if (traced.replay !== replay || traced.generation !== replay.generation || trace.nSteps !== Math.max(1, nSteps) || trace.nSeries !== nTerms + 1 || !plan) {
      trace.reset(plan ? nTerms + 1 : 0, nSteps);
      traced = { replay, generation: replay.generation, count: 0 };
    }
    for (let k = traced.count; plan && k < replay.length; k++) {
      const f = replay.frames[k];
      trace.add(f.step ?? k, [...f.term_energies, f.total]);
    }
    traced.count = replay.length;
  }

  function renderCurves(nTerms) {
    updateTrace(nTerms);
    const canvas = $('curves');
    if (drawnVersion !== trace.version) {
      drawTrace(curvesImage.getContext('2d'), trace, canvas.width, canvas.height);
      drawnVersion = trace.version;
    }
    const ctx = canvas.getContext('2d');
    ctx.clearRect(0, 0, canvas.width, canvas.height);
    ctx.drawImage(curvesImage, 0, 0);
    if (trace.count > 0) drawCursor(ctx, trace, replay.current?.step ?? replay.index, canvas.height);
  }

  function render() {
    dirty = false;
    $('scrub').max = Math.max(0, replay.length - 1);
    $('scrub').value = replay.index;
    const frame = replay.current;
    $('step-label').textContent = stepLabel(plan, replay);
    $('play').textContent = replay.playing ? 'Pause' : 'Play';
    const terms = plan?.terms ?? [];
    const labels = terms.map(termLabel);
    renderCurves(terms.length);
    const legend = $('legend');
    legend.replaceChildren();
    // The badges are the core's verdicts: the plan's on its goal, else the shown frame's.
    const goal = showingGoal(plan, replay) ? plan.result : null;
    const energies = goal ? goal.terms.map((t) => t.energy) : frame?.term_energies;
    const now = verdictsOf(terms.length, goal ? goal.terms.map((t) => t.satisfied) : frame?.satisfied);
    labels.forEach((label, i) => legend.appendChild(legendItem(SERIES_COLORS[i % SERIES_COLORS.length], label, energies?.[i], now[i])));
    if (plan && (goal || frame)) legend.appendChild(legendItem('#ffffff', 'total (terms floored + priors)', goal ? goal.total : frame.total, undefined));
    // The thumbnails and the actions change only with the result and the chain picked.
    const key = plan?.result ? `${plan.id}:${plan.chosen}:${hooks.scene().objects.length}` : null;
    if (key !== chainsKey) {
      chainsKey = key;
      renderChains();
      renderActions();
    }
  }

  /** The plan's outcome: what moved, and its pick-and-place actions in order. */
  function renderActions() {
    const list = $('actions');
    list.replaceChildren();
    const result = plan?.result;
    $('plan-moved').textContent = movedLine(result);
    if (!result) return;
    actionLines(result).forEach((line, k) => {
      const li = document.createElement('li');
      li.textContent = line;
      li.dataset.pick = result.actions[k].pick;
      if (result.actions[k].temporary) li.className = 'temporary';
      list.appendChild(li);
    });
  }

  function renderChains() {
    const box = $('chains');
    box.replaceChildren();
    if (!plan?.result) return;
    const shown = plan;
    const current = hooks.scene();
    const ws = current.workspace;
    const w = 96;
    const h = 48;
    const view = fitView(ws, w, h, 2);
    shown.result.chains.forEach((chain, k) => {
      const div = document.createElement('div');
      div.className = `chain${k === shown.chosen ? ' chosen' : ''}`;
      div.dataset.chain = k;
      const svg = svgEl('svg', { viewBox: `0 0 ${w} ${h}` }, div);
      const r = workspaceRect(view, ws);
      svgEl('rect', { x: r.left, y: r.top, width: r.width, height: r.height, fill: '#20252e' }, svg);
      current.objects.forEach((o, i) => {
        const b = screenRect(view, footprint(o, chain.centers[i]));
        svgEl('rect', { x: b.left, y: b.top, width: Math.max(1, b.width), height: Math.max(1, b.height), fill: css(colorOf(o)) }, svg);
      });
      const caption = document.createElement('div');
      caption.textContent = chainCaption(chain, k, shown.result.best_chain);
      div.appendChild(caption);
      div.addEventListener('click', () => {
        shown.chosen = k;
        replay.seek(replay.length - 1);
        hooks.updateButtons();
        afterMove();
      });
      box.appendChild(div);
    });
  }

  function onMessage(msg) {
    if (!plan || msg.id !== plan.id) return;
    const what = applyPlanMessage(plan, replay, msg);
    if (what === 'ignored') return;
    if (what === 'started') {
      hooks.termsChanged();
    } else if (what === 'frame') {
      // Drawn on the next animation frame, with whatever else came before it.
      if (msg.type === 'live_frame') document.body.dataset.liveFrames = String(plan.nLive);
      frameMoved = true;
      changed();
      hooks.markMoved();
      return;
    } else if (what === 'done') {
      document.body.dataset.plan = 'done';
      hooks.setStatus(doneLine(msg));
      hooks.updateButtons();
    } else if (what === 'cancelled') {
      drop(false);
      hooks.setStatus('plan cancelled');
      hooks.updateButtons();
    }
    frameMoved = true;
    changed();
    hooks.markDirty();
  }

  /** After the replay moved: the panel, the table and the landscape follow. */
  function afterMove() {
    render();
    hooks.markDirty();
    hooks.requestLandscape();
  }

  /** While an execution runs the table shows the arm: the replay waits. */
  function replayWaits() {
    return hooks.executionRunning();
  }

  function togglePlay() {
    if (replayWaits()) return;
    replay.toggle();
    render();
  }

  function step(delta) {
    if (replayWaits()) return;
    replay.step(delta);
    afterMove();
  }

  for (const t of ['plan_started', 'live_frame', 'frames', 'plan_done', 'cancelled']) client.on(t, onMessage);
  // A plan still running died with the connection.
  client.on('closed', () => {
    if (!plan || plan.result) return;
    drop(true);
    render();
    hooks.updateButtons();
  });
  $('plan').onclick = start;
  $('cancel').onclick = cancel;
  $('play').onclick = togglePlay;
  $('step-back').onclick = () => step(-1);
  $('step-fwd').onclick = () => step(1);
  $('scrub').addEventListener('input', () => {
    replay.seek(Number($('scrub').value));
    afterMove();
  });
  const replayTitles = Object.fromEntries(['play', 'step-back', 'step-fwd', 'scrub'].map((id) => [id, $(id).title]));
  setOptions($('replay-speed'), REPLAY_SPEEDS.map((v) => ({ value: String(v), text: speedLabel(v) })));
  $('replay-speed').value = 'auto';
  $('replay-speed').addEventListener('change', () => {
    replay.setSpeed($('replay-speed').value);
    render();
  });
  $('accept').onclick = accept;
  $('discard').onclick = discard;
  $('settings-reset').onclick = () => defaults && fillSettings(defaults);

  return {
    /** The plan shown (newPlan's fields), or null. */
    get plan() {
      return plan;
    },
    get replay() {
      return replay;
    },
    /** The terms the plan optimises, else the instruction's as parsed. */
    terms: () => (plan?.terms?.length ? plan.terms : hooks.parsedTerms()),
    /** The plan's replay is shown (for the table's start ghosts). */
    ghosts: () => (plan && replay.length > 0 ? plan : null),
    /** What Record .rrd plans again: the plan shown with its own settings, else the instruction
     *  with the current settings; null when it may not be asked (the status says why). */
    toRecord() {
      const text = plan?.text ?? hooks.instructionText().trim();
      const settings = plan?.settings ?? readSettings();
      return mayAskAbout(text, 'recordings are of the tab\'s scene: press "Back to scene" first') ? { text, settings } : null;
    },
    /** The server's default settings (the welcome's): the fields show them. */
    welcome(settings) {
      defaults = settings;
      fillSettings(settings);
    },
    start,
    cancel,
    discard,
    togglePlay,
    step,
    /** Pauses the replay (an execution takes the table); its button says so at once. */
    pause() {
      replay.pause();
      render();
    },
    /** One animation frame at `now` ms: a playing replay shows the frame its speed has reached,
     *  and whatever changed since the last frame is drawn, once. */
    tick(now) {
      if (replay.playing && replay.tick(now)) {
        frameMoved = true;
        changed();
        hooks.markMoved();
      }
      // The landscape follows the frame shown; while frames stream or play, once a second (each
      // is a 64 × 64 grid the server evaluates and the page decodes and draws), then at once.
      const streaming = replay.playing || (plan && !plan.result);
      if (frameMoved && (!streaming || now - landscapeAskedMs >= LANDSCAPE_EVERY_MS)) {
        frameMoved = false;
        landscapeAskedMs = now;
        hooks.requestLandscape();
      }
      if (dirty) render();
    },
    /** An error reply: when it is about the plan, the plan is gone. */
    onError(msg) {
      if (!plan || msg.id !== plan.id) return;
      drop(false);
      render();
      hooks.updateButtons();
    },
    render,
    updateButtons() {
      const done = Boolean(plan?.result);
      const onGoal = done && plan.chosen === plan.result.best_chain;
      $('accept').disabled = !onGoal || hooks.executionRunning();
      $('accept').title = done && !onGoal ? 'Accept applies the plan\'s goal: pick the ★ chain to see it' : 'Move every object to the plan\'s goal (Ctrl+Z undoes it)';
      $('discard').disabled = !plan;
      const waits = replayWaits();
      for (const [id, title] of Object.entries(replayTitles)) {
        $(id).disabled = waits;
        $(id).title = waits ? 'the table shows the execution: the replay waits until it ends' : title;
      }
    },
  };
}
