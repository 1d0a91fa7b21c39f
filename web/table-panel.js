// The table: the scene from above as SVG (the boxes at the centres shown, their roles and the
// hovered ones outlined, a plan's ghosts, the arm preview's tool path, an execution's goal, the
// landscape under the boxes and its arrows over them, the selected box's resize handle), and the
// pointer on it: drag a box, resize the selected one by its handle, pan, zoom. It owns the view
// transform, the drag in progress, the hovered ids, the tool path and what it last drew.

import { fitView, toScreen, toWorld, zoomAt, panBy, footprint, screenRect, workspaceRect, hitTest, onHandle, handlePixel } from './view.js';
import * as edit from './edit.js';
import { colorOf, css, textColorOn, ROLE_COLORS } from './colors.js';
import { boxStyle, pathThrough } from './table.js';
import { $, svgEl } from './dom.js';

/**
 * Wires the table. `hooks` are the page's: present() (the editor's scene), selected(),
 * select(id|null), commit(scene), centers() (where the objects are shown, scene order), roles()
 * (id -> role), ghosts() (the plan whose replay shows, for its start ghosts, or null), planShown()
 * (a plan is shown: no resize handle, and grabbing a box discards it), executionGoal(),
 * drawUnder(svg, view) and drawOver(svg, view) (the landscape), grab(id) (a box is grabbed),
 * dragged() (a box moved a step), edited() (the buttons follow), drawn(scene, centers) (after each
 * draw: the 3D view follows).
 */
export function createTablePanel(hooks) {
  let view = null;
  let drag = null;
  let drawn = null;
  let dirty = true;
  // Only the shown centres changed (a plan's frame): the drawn boxes slide, nothing is rebuilt.
  let moved = false;
  let hoverIds = null;
  let armPath = null;

  /** The scene drawn: the one a drag in progress makes, else the editor's. */
  function scene() {
    return drag?.scene ?? hooks.present();
  }

  function markDirty() {
    dirty = true;
  }

  /** The table's view transform, fitted to the table's size when there is none (at the start,
   *  and after a resize or Fit view). */
  function tableView() {
    if (!view) {
      const svg = $('table');
      view = fitView(scene().workspace, svg.clientWidth || 800, svg.clientHeight || 500);
    }
    return view;
  }

  function drawObject(svg, object, centers, i, roles) {
    const r = screenRect(tableView(), footprint(object, centers[i]));
    const g = svgEl('g', { 'data-id': object.id, class: 'obj' }, svg);
    const style = boxStyle(object, r);
    const rx = style.rx;
    svgEl('rect', { x: r.left, y: r.top, width: r.width, height: r.height, rx, fill: style.fill, stroke: style.stroke, 'stroke-width': style.strokeWidth }, g);
    const role = roles.get(object.id);
    const hovered = hoverIds?.includes(object.id);
    if (role || hovered) {
      svgEl('rect', { x: r.left - 4, y: r.top - 4, width: r.width + 8, height: r.height + 8, rx: rx + 3, fill: 'none', stroke: hovered ? '#ffffff' : ROLE_COLORS[role], 'stroke-width': hovered ? 3 : 2, 'stroke-dasharray': hovered ? '' : '5 3', class: `role-${role ?? 'hover'}` }, g);
    }
    if (hooks.selected() === object.id) {
      svgEl('rect', { x: r.left - 2, y: r.top - 2, width: r.width + 4, height: r.height + 4, rx: rx + 1, fill: 'none', stroke: '#fff', 'stroke-width': 1.5 }, g);
    }
    const label = svgEl('text', { x: r.left + r.width / 2, y: r.top + r.height + 12, 'text-anchor': 'middle', class: 'obj-label' }, g);
    label.textContent = `${object.id} ${object.color} ${object.category}`;
    if (!style.ring && r.width > 18) {
      const mark = svgEl('text', { x: r.left + r.width / 2, y: r.top + r.height / 2 + 4, 'text-anchor': 'middle', 'font-size': 10, fill: textColorOn(colorOf(object)), 'pointer-events': 'none' }, g);
      mark.textContent = object.id;
    }
  }

  function render() {
    const svg = $('table');
    const current = scene();
    const v = tableView();
    svg.replaceChildren();
    const ws = workspaceRect(v, current.workspace);
    svgEl('rect', { x: ws.left, y: ws.top, width: ws.width, height: ws.height, fill: '#20252e', stroke: '#5b6474', 'stroke-width': 1.5 }, svg);
    hooks.drawUnder(svg, v);

    // The robot sits at the top edge (x min), facing +x (screen down).
    const base = toScreen(v, [current.workspace.x[0], 0]);
    svgEl('path', { d: `M ${base[0] - 14} ${base[1] - 4} L ${base[0] + 14} ${base[1] - 4} L ${base[0]} ${base[1] - 18} Z`, fill: '#5b6474' }, svg);
    const robotLabel = svgEl('text', { x: base[0] + 18, y: base[1] - 8, class: 'axis-label' }, svg);
    robotLabel.textContent = 'robot  (↓ +x, → +y)';

    const roles = hooks.roles();
    const centers = hooks.centers();
    const ghosts = hooks.ghosts();
    for (const id of ghosts?.movable ?? []) {
      const i = current.objects.findIndex((o) => o.id === id);
      if (i < 0 || !ghosts.startCenters[i]) continue;
      const r = screenRect(v, footprint(current.objects[i], ghosts.startCenters[i]));
      svgEl('rect', { x: r.left, y: r.top, width: r.width, height: r.height, fill: 'none', stroke: css(colorOf(current.objects[i])), 'stroke-dasharray': '4 3', opacity: 0.7, class: 'ghost' }, svg);
      const from = toScreen(v, ghosts.startCenters[i]);
      const to = toScreen(v, centers[i]);
      svgEl('line', { x1: from[0], y1: from[1], x2: to[0], y2: to[1], stroke: '#8a94a3', 'stroke-dasharray': '2 3', class: 'ghost-line', 'data-id': id }, svg);
    }

    current.objects.forEach((object, i) => drawObject(svg, object, centers, i, roles));

    // The arm preview's tool path, from above.
    if (armPath?.length) {
      const d = pathThrough(armPath.map((p) => toScreen(v, [p[0], p[1]])));
      svgEl('path', { d, fill: 'none', stroke: '#ffc914', 'stroke-width': 1.5, 'stroke-dasharray': '5 3', class: 'arm-path' }, svg);
    }

    // While an execution is shown: where the plan wanted each object, dashed.
    for (const g of hooks.executionGoal()?.objects ?? []) {
      const i = current.objects.findIndex((o) => o.id === g.id);
      if (i < 0) continue;
      const r = screenRect(v, footprint(current.objects[i], [g.position[0], g.position[1]]));
      svgEl('rect', { x: r.left, y: r.top, width: r.width, height: r.height, fill: 'none', stroke: '#ffffff', 'stroke-dasharray': '3 3', opacity: 0.55, class: 'exec-goal', 'data-id': g.id }, svg);
    }

    hooks.drawOver(svg, v);

    const selected = current.objects.find((o) => o.id === hooks.selected());
    if (selected && !hooks.planShown()) {
      const [hx, hy] = handlePixel(v, selected);
      svgEl('rect', { x: hx - 5, y: hy - 5, width: 10, height: 10, fill: '#fff', stroke: '#000', class: 'resize-handle', 'data-handle': selected.id }, svg);
    }
    dirty = false;
    moved = false;
    const groups = new Map([...svg.querySelectorAll('g.obj')].map((g) => [g.dataset.id, g]));
    const ghostLines = new Map([...svg.querySelectorAll('line.ghost-line')].map((l) => [l.dataset.id, l]));
    drawn = { scene: current, centers, groups, ghostLines, ghosts };
    hooks.drawn(current, centers);
  }

  /** Slides the drawn boxes (and the lines from their start ghosts) to `centers` without
   *  redrawing the table (while an execution runs or a plan's frames move them); what else
   *  changed since the table was drawn needs `render`. */
  function moveTable(centers) {
    const { scene: drawnScene, centers: drawnAt, groups, ghostLines, ghosts } = drawn;
    const current = scene();
    if (current !== drawnScene || !view || ghosts !== hooks.ghosts()) {
      render();
      return;
    }
    current.objects.forEach((o, i) => {
      const from = toScreen(tableView(), drawnAt[i]);
      const to = toScreen(tableView(), centers[i]);
      groups.get(o.id)?.setAttribute('transform', `translate(${to[0] - from[0]} ${to[1] - from[1]})`);
      const line = ghostLines.get(o.id);
      if (line) {
        line.setAttribute('x2', to[0]);
        line.setAttribute('y2', to[1]);
      }
    });
    dirty = false;
    moved = false;
    hooks.drawn(current, centers);
  }

  // ---------------------------------------------------------------- pointer: drag, resize, pan, zoom

  function pixelOf(event) {
    const r = $('table').getBoundingClientRect();
    return [event.clientX - r.left, event.clientY - r.top];
  }

  function onPointerDown(event) {
    const pixel = pixelOf(event);
    const current = scene();
    const selected = current.objects.find((o) => o.id === hooks.selected());
    $('table').setPointerCapture(event.pointerId);
    if (selected && !hooks.planShown() && onHandle(tableView(), selected, pixel)) {
      drag = { kind: 'resize', id: selected.id, base: current, scene: current, moved: false };
      return;
    }
    const hit = hitTest(tableView(), current.objects, pixel, hooks.centers());
    if (hit) {
      hooks.grab(hit);
      const object = current.objects.find((o) => o.id === hit);
      const world = toWorld(tableView(), pixel);
      const grab = [world[0] - object.position[0], world[1] - object.position[1]];
      drag = { kind: 'move', id: hit, base: current, scene: current, grab, moved: false };
      hooks.select(hit);
    } else {
      drag = { kind: 'pan', last: pixel, moved: false };
      hooks.select(null);
    }
  }

  function onPointerMove(event) {
    if (!drag) return;
    const pixel = pixelOf(event);
    if (drag.kind === 'pan') {
      view = panBy(tableView(), pixel[0] - drag.last[0], pixel[1] - drag.last[1]);
      drag.last = pixel;
    } else if (drag.kind === 'move') {
      const world = toWorld(tableView(), pixel);
      drag.scene = edit.moveObject(drag.base, drag.id, [world[0] - drag.grab[0], world[1] - drag.grab[1]]);
      drag.moved = true;
      hooks.dragged();
    } else if (drag.kind === 'resize') {
      const object = drag.base.objects.find((o) => o.id === drag.id);
      const world = toWorld(tableView(), pixel);
      const size = [2 * Math.abs(world[0] - object.position[0]), 2 * Math.abs(world[1] - object.position[1])];
      drag.scene = edit.resizeObject(drag.base, drag.id, size);
      drag.moved = true;
    }
    hooks.edited();
    markDirty();
  }

  function onPointerUp() {
    const done = drag;
    drag = null;
    if (done && done.kind !== 'pan' && done.moved) hooks.commit(done.scene);
    markDirty();
  }

  function onWheel(event) {
    event.preventDefault();
    view = zoomAt(tableView(), pixelOf(event), Math.exp(-event.deltaY * 0.0015));
    markDirty();
  }

  function resetView() {
    view = null;
    markDirty();
  }

  const svg = $('table');
  svg.addEventListener('pointerdown', onPointerDown);
  svg.addEventListener('pointermove', onPointerMove);
  svg.addEventListener('pointerup', onPointerUp);
  svg.addEventListener('pointercancel', onPointerUp);
  svg.addEventListener('wheel', onWheel, { passive: false });
  // The table's size changes with the window and when the 3D view opens or closes: fit again.
  new ResizeObserver(resetView).observe($('table-wrap'));
  $('view-reset').onclick = resetView;

  return {
    scene,
    markDirty,
    /** Only the centres shown changed: the next frame slides the boxes. */
    markMoved: () => {
      moved = true;
    },
    /** Fits the view to the table again on the next draw. */
    forgetView: () => {
      view = null;
    },
    /** Draws the whole table on the next frame (an execution's first frame). */
    forgetDrawn: () => {
      drawn = null;
    },
    /** Outlines the objects `ids` as hovered (null: none). */
    setHover(ids) {
      hoverIds = ids;
      markDirty();
    },
    /** Draws the arm preview's tool path (table-frame points, metres; null: none). */
    setArmPath(points) {
      armPath = points;
      markDirty();
    },
    armPath: () => armPath,
    /** Draws what changed, if anything did: while objects move (`moving`), the drawn boxes slide
     *  to the shown centres; else the table is drawn again. */
    redraw(moving) {
      if (dirty && !(moving && drawn)) render();
      else if ((dirty || moved) && drawn) moveTable(hooks.centers());
      else if (dirty || moved) render();
    },
  };
}
