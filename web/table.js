// What the table shows, as plain functions: the centres it draws the objects at (an execution's
// frame, the plan's goal or a chain's end, the replay's frame, or the scene's own), each box's
// look, the paths drawn over it, the selection's line, and the goal the 3D view ghosts. No DOM:
// node tests cover it.

import { centersOf, applyCenters } from './edit.js';
import { frameCenters } from './execution.js';
import { goalCenters } from './replay.js';
import { showingEnd, showingGoal } from './plan.js';
import { colorOf, css } from './colors.js';

const ROUND = ['cylinder', 'bowl', 'ring', 'plate', 'cup', 'ball', 'sphere'];

/** Centres drawn on the table (scene order, world metres): the execution's `frame` while one is
 *  shown; the plan's goal or a chain's end at the end of a done plan; the replay's frame (or the
 *  latest live frame) while a plan is shown; else the scene's own. */
export function shownCenters({ frame, plan, replay, scene }) {
  if (frame) return frameCenters(frame, scene);
  if (showingGoal(plan, replay)) return goalCenters(plan.result, scene);
  if (showingEnd(plan, replay)) return plan.result.chains[plan.chosen].centers;
  if (plan && replay.current) return replay.current.centers;
  return centersOf(scene);
}

/** How a box of `object` is drawn in its screen rectangle `rect` (pixels): round kinds with
 *  round corners, a ring as a thick outline, anything else filled in its colour. */
export function boxStyle(object, rect) {
  const category = String(object.category).toLowerCase();
  const round = ROUND.includes(category.replace(/s$/, ''));
  const ring = category.startsWith('ring');
  const rgb = colorOf(object);
  return {
    rx: round ? Math.min(rect.width, rect.height) / 2 : 3,
    ring,
    fill: ring ? 'none' : css(rgb, 0.92),
    stroke: ring ? css(rgb) : 'rgba(0,0,0,0.5)',
    strokeWidth: ring ? Math.max(3, Math.min(rect.width, rect.height) * 0.18) : 1,
  };
}

/** An SVG path through screen points: `M x y L x y …`. */
export function pathThrough(points) {
  return points.map(([x, y], k) => `${k ? 'L' : 'M'} ${x} ${y}`).join(' ');
}

/** An SVG path of an arrow from screen point `p` to `q` with a head of two `head`-pixel strokes. */
export function arrowPath(p, q, head = 4) {
  const angle = Math.atan2(q[1] - p[1], q[0] - p[0]);
  const wing = (turn) => `M ${q[0]} ${q[1]} L ${q[0] - head * Math.cos(angle + turn)} ${q[1] - head * Math.sin(angle + turn)}`;
  return `M ${p[0]} ${p[1]} L ${q[0]} ${q[1]} ${wing(-0.5)} ${wing(0.5)}`;
}

/** The line under the table about the selected object (empty without one). */
export function selectionLine(object) {
  if (!object) return '';
  return `${object.id}: ${object.color} ${object.category}, x ${object.position[0].toFixed(3)} y ${object.position[1].toFixed(3)}, size ${object.size[0].toFixed(3)} × ${object.size[1].toFixed(3)}`;
}

/** The goal the 3D view ghosts: an execution's goal, else a done plan's goal applied to `scene`,
 *  else none (null). */
export function ghostGoal(execution, plan, scene) {
  if (execution?.goal) return execution.goal;
  return plan?.result ? applyCenters(scene, goalCenters(plan.result, scene)) : null;
}

/** A key that changes exactly when `goal`'s objects or their positions do ('' for none). */
export function goalKey(goal) {
  return goal ? JSON.stringify(goal.objects.map((o) => [o.id, o.position])) : '';
}
