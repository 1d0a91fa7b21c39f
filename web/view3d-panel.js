// The 3D view's panel: opened and closed by its button (and by an execution), three.js loaded the
// first time it opens (view3d.js), or a line saying why it is off without WebGL. It shows what the
// table shows: an execution's frame with the arm's links, else the objects at the table's centres
// and the arm at home, with the goal's ghosts once there is one.

import * as edit from './edit.js';
import { goalKey } from './table.js';
import { $ } from './dom.js';

/**
 * Wires the panel. `hooks` are the page's: armPath() (the arm preview's tool path), running()
 * (an execution runs), frame() (the execution's sim frame shown, or null), goal(scene) (the goal
 * to ghost, or null), selected(), select(id) (a click on an object), markDirty().
 */
export function createView3dPanel(hooks) {
  let view = null;
  let loading = null;
  let shownGoal = '';
  let robot = null;

  /** Opens the view, loading three.js the first time; without WebGL it says why it is off. */
  function open() {
    const panel = $('view3d');
    panel.hidden = false;
    $('view3d-toggle').setAttribute('aria-pressed', 'true');
    $('view3d-toggle').textContent = 'Hide 3D';
    if (view) view.paused = false;
    if (!loading) {
      loading = (async () => {
        try {
          const module = await import('./view3d.js');
          const problem = module.webglProblem();
          if (problem) throw new Error(problem);
          view = new module.View3d(panel, { robot, onSelect: (id) => hooks.select(id) });
          view.setPath(hooks.armPath());
          view.live = hooks.running();
          document.body.dataset.view3d = 'on';
          $('view3d-reset').disabled = false;
          $('view3d-info').textContent = 'UR5e, safety box (yellow), overhead camera (blue); ghosts: the goal';
          hooks.markDirty();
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
    return loading;
  }

  function close() {
    $('view3d').hidden = true;
    $('view3d-toggle').setAttribute('aria-pressed', 'false');
    $('view3d-toggle').textContent = 'Show 3D';
    if (view) view.paused = true;
  }

  $('view3d-toggle').onclick = () => ($('view3d').hidden ? open() : close());
  $('view3d-reset').onclick = () => view?.resetCamera();

  return {
    /** The View3d once loaded, else null. */
    get view() {
      return view;
    },
    /** The simulated arm of the welcome (`robot`). */
    welcome(arm) {
      robot = arm;
    },
    open,
    /** Follows the table: `current` scene with its objects at `centers`. */
    follow(current, centers) {
      if (!view) return;
      const shown = hooks.frame();
      if (shown) {
        view.setScene(current);
        view.setFrame(shown, shown.links);
      } else {
        view.setScene(edit.applyCenters(current, centers));
        view.setArm(robot.home_links, false);
      }
      const goal = hooks.goal(current);
      const key = goalKey(goal);
      if (key !== shownGoal) {
        shownGoal = key;
        view.setGoal(goal);
      }
      view.select(hooks.selected());
    },
    setPath: (points) => view?.setPath(points),
    select: (id) => view?.select(id),
    /** Whether the view redraws at every frame (an execution runs or replays). */
    setLive(live) {
      if (view) view.live = live;
    },
  };
}
