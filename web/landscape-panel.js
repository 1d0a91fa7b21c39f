// The Landscape panel: the energy of one object moved over the table (`landscape`, one request in
// flight and at most one waiting), for the total or one term, at the replay's iteration while a
// plan is shown; drawn under the table's boxes as a heatmap, with descent arrows over them, and a
// log colour scale. Its object is the goal's first moving object unless the person picked another
// for the goal shown (a new plan defaults again). While a teach example is open the Teach panel
// asks its own.

import { heatmapPixels, descentArrows, settleLandscape, moverIds, objectChoice, pickFor, termChoice, landscapeCaption } from './landscape.js';
import { termLabel } from './replay.js';
import { toScreen, screenRect } from './view.js';
import { css, heatColor } from './colors.js';
import { arrowPath } from './table.js';
import { $, svgEl, setOptions } from './dom.js';

/**
 * Wires the panel. `hooks` are the page's: ready() (the page has a scene), scene() (as drawn),
 * editing() and teachRequest() (a teach example's landscape instead), plan() and replay() (the
 * plan shown), instructionText() and parsed() (the instruction as typed and as parsed), terms()
 * (the plan's or the parse's), centers() (where the objects are shown), markDirty().
 */
export function createLandscapePanel(client, hooks) {
  // The reply drawn, its image as a data URL and the <image> showing it (kept across redraws: a
  // new one would decode the PNG again); the request in flight and whether another waits; the
  // person's pick of the object ({goal, id}, see `goalShown`) and whether the select shows the
  // goal's first mover by default.
  const state = { landscape: null, image: null, imageEl: null, lsInFlight: null, lsPending: false, count: 0, pick: null, byDefault: false };

  /** The goal whose landscape is shown: the plan (each new plan is another), else the instruction. */
  function goalShown() {
    return hooks.plan() ?? hooks.instructionText().trim();
  }

  /** Why the object shown was chosen, when the page chose it; null when the person did. */
  function why(object) {
    if (!state.byDefault || object !== $('ls-object').value) return null;
    return hooks.plan() ? 'the first object the plan moves' : 'the first object the instruction moves';
  }

  function request() {
    if (!$('ls-show').checked || !hooks.ready()) return;
    if (hooks.editing()) {
      hooks.teachRequest();
      return;
    }
    const plan = hooks.plan();
    const parsed = hooks.parsed();
    const text = (plan?.text ?? hooks.instructionText()).trim();
    const object = $('ls-object').value;
    if (!text || !object || (parsed && parsed.error && !plan)) return;
    if (state.lsInFlight) {
      state.lsPending = true;
      return;
    }
    const term = $('ls-term').value === '' ? null : Number($('ls-term').value);
    const replay = hooks.replay();
    const step = plan && replay.current ? replay.index : null;
    state.lsInFlight = client.send('landscape', { text, object, term, centers: hooks.centers(), step });
  }

  function settled(id) {
    return settleLandscape(state, id, request);
  }

  /** Draws a `landscape` reply under the objects; `info` overrides the line under the scale. */
  function show(msg, info = null) {
    state.landscape = msg;
    const n = msg.cells;
    const canvas = document.createElement('canvas');
    canvas.width = n;
    canvas.height = n;
    canvas.getContext('2d').putImageData(new ImageData(heatmapPixels(msg), n, n), 0, 0);
    state.image = canvas.toDataURL();
    $('ls-min').textContent = msg.range[0].toPrecision(3);
    $('ls-max').textContent = msg.range[1].toPrecision(3);
    $('ls-info').textContent = info ?? landscapeCaption(msg, why(msg.object));
    state.count += 1;
    document.body.dataset.landscapes = String(state.count);
    document.body.dataset.landscapeSum = String(msg.energy.reduce((a, b) => a + b, 0));
    hooks.markDirty();
  }

  function clear() {
    state.landscape = null;
    state.image = null;
    $('ls-info').textContent = '';
    hooks.markDirty();
  }

  function updateObjectSelect() {
    const select = $('ls-object');
    const movers = moverIds(hooks.plan()?.movable, hooks.terms());
    const { options, value, byDefault } = objectChoice(hooks.scene().objects, movers, pickFor(state.pick, goalShown()));
    setOptions(select, options);
    select.value = value;
    state.byDefault = byDefault;
  }

  function updateTermSelect() {
    const select = $('ls-term');
    const { options, value } = termChoice(hooks.terms().map(termLabel), select.value);
    setOptions(select, options);
    select.value = value;
  }

  function drawScaleBar() {
    const c = $('ls-scale');
    const ctx = c.getContext('2d');
    for (let x = 0; x < c.width; x++) {
      ctx.fillStyle = css(heatColor(x / (c.width - 1)));
      ctx.fillRect(x, 0, 1, c.height);
    }
  }

  client.on('cancelled', (msg) => settled(msg.id));
  client.on('landscape', (msg) => {
    if (!settled(msg.id) || hooks.editing()) return;
    show(msg);
  });
  client.on('closed', () => {
    state.lsInFlight = null;
    state.lsPending = false;
  });
  $('ls-object').addEventListener('change', () => {
    state.pick = { goal: goalShown(), id: $('ls-object').value };
    state.byDefault = false;
  });
  for (const id of ['ls-show', 'ls-object', 'ls-term', 'ls-arrows']) {
    $(id).addEventListener('change', () => {
      hooks.markDirty();
      request();
    });
  }
  drawScaleBar();

  return {
    /** The reply drawn, or null. */
    get landscape() {
      return state.landscape;
    },
    request,
    show,
    clear,
    updateObjectSelect,
    updateTermSelect,
    /** The object `id` was selected: when the plan moves it, its landscape is shown (the
     *  person's pick for this goal). */
    follow(id) {
      if (!id || !moverIds([], hooks.terms()).has(id)) return;
      $('ls-object').value = id;
      state.pick = { goal: goalShown(), id };
      state.byDefault = false;
      request();
    },
    /** An error reply: whether it answered the landscape in flight (then it is shown here). */
    onError(msg) {
      if (!settled(msg.id)) return false;
      $('ls-info').textContent = msg.error.human ?? msg.error.message;
      return true;
    },
    /** Draws the heatmap on the table's `svg` (under the boxes). */
    drawUnder(svg, view) {
      const l = state.landscape;
      if (!$('ls-show').checked || !state.image || !l) return;
      const r = screenRect(view, { mins: [l.x_range[0], l.y_range[0]], maxs: [l.x_range[1], l.y_range[1]] });
      if (state.imageEl?.getAttribute('href') !== state.image) {
        state.imageEl = svgEl('image', { href: state.image, preserveAspectRatio: 'none', opacity: 0.85, id: 'landscape-image' });
      }
      for (const [k, v] of Object.entries({ x: r.left, y: r.top, width: r.width, height: r.height })) state.imageEl.setAttribute(k, v);
      svg.appendChild(state.imageEl);
    },
    /** Draws the descent arrows on the table's `svg` (over the boxes). */
    drawOver(svg, view) {
      if (!$('ls-show').checked || !$('ls-arrows').checked || !state.landscape) return;
      const arrows = svgEl('g', { id: 'landscape-arrows', stroke: 'rgba(255,255,255,0.75)', 'stroke-width': 1.2 }, svg);
      for (const a of descentArrows(state.landscape, 4, 0.035)) {
        svgEl('path', { d: arrowPath(toScreen(view, a.from), toScreen(view, a.to), 4), fill: 'none' }, arrows);
      }
    },
  };
}
