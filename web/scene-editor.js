// The scene editor: the History the table edits (the tab's own, or a teach example's while one is
// open), the selected object, and the edits that make a new scene version: add, duplicate, delete,
// undo, redo, and whatever another panel commits. Each change tells the server (the tab's own
// scene only: an example's stays in the page) and then the page's other panels.

import { History } from './history.js';
import * as edit from './edit.js';
import { selectionLine } from './table.js';
import { $ } from './dom.js';

/**
 * Wires the editor's buttons. `hooks` are the page's: scene() (the scene drawn, a drag in
 * progress included), editing() (a teach example is open), closeExample(), discardPlan(),
 * forgetView() (fit the table again), changed() (every panel that follows a scene change),
 * selected(id) (every panel that follows the selection), updateButtons() (all of the page's).
 */
export function createSceneEditor(client, hooks) {
  let history = null;
  let selected = null;

  function sceneChanged({ send = true } = {}) {
    if (send && !hooks.editing()) client.send('set_scene', { scene: history.present });
    if (selected && !hooks.scene().objects.some((o) => o.id === selected)) selected = null;
    hooks.changed();
  }

  /** Makes `next` the scene (undoable): any plan shown is discarded. */
  function commit(next) {
    history.push(next);
    hooks.discardPlan();
    sceneChanged();
  }

  function select(id) {
    selected = id;
    hooks.selected(id);
    hooks.updateButtons();
  }

  function undo() {
    hooks.discardPlan();
    history.undo();
    sceneChanged();
  }

  function redo() {
    hooks.discardPlan();
    history.redo();
    sceneChanged();
  }

  function deleteSelected() {
    if (selected) commit(edit.deleteObject(history.present, selected));
  }

  $('undo').onclick = undo;
  $('redo').onclick = redo;
  $('obj-add').onclick = () => {
    const size = ['new-sx', 'new-sy', 'new-sz'].map((id) => Math.max(0.01, Number($(id).value) || 0.05));
    const category = $('new-category').value.trim() || 'cube';
    const color = $('new-color').value.trim() || 'gray';
    const { scene: next, id } = edit.addObject(history.present, { category, color, size });
    commit(next);
    select(id);
  };
  $('obj-duplicate').onclick = () => {
    if (!selected) return;
    const { scene: next, id } = edit.duplicateObject(history.present, selected);
    commit(next);
    select(id);
  };
  $('obj-delete').onclick = deleteSelected;

  return {
    /** The History edited (null until the server's welcome). */
    get history() {
      return history;
    },
    get selected() {
      return selected;
    },
    /** The tab's first scene, from the welcome (the panels follow at `sceneChanged`). */
    start(scene) {
      history = new History(scene);
    },
    sceneChanged,
    commit,
    /** Makes `next` the scene (undoable) without discarding the plan: the plan's own goal. */
    push(next) {
      history.push(next);
      sceneChanged();
    },
    /** A scene the server handed over (opened, uploaded, generated): `before()` runs once it is
     *  the present, before the panels follow it. */
    load(scene, before = null) {
      hooks.closeExample();
      hooks.discardPlan();
      history.push(scene);
      hooks.forgetView();
      before?.();
      sceneChanged({ send: false });
    },
    /** Shows another scene history on the table (a teach example's, or the tab's own again). */
    setHistory(next) {
      history = next;
      selected = null;
      hooks.discardPlan();
      sceneChanged({ send: false });
    },
    select,
    undo,
    redo,
    deleteSelected,
    updateButtons() {
      $('undo').disabled = !history.canUndo;
      $('redo').disabled = !history.canRedo;
      $('obj-duplicate').disabled = !selected;
      $('obj-delete').disabled = !selected;
      $('selection-info').textContent = selectionLine(hooks.scene().objects.find((o) => o.id === selected));
    },
  };
}
