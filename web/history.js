// Undo and redo over immutable scene versions.

export class History {
  constructor(initial, limit = 200) {
    this.past = [];
    this.present = initial;
    this.future = [];
    this.limit = limit;
  }

  /** Makes `scene` the present; the old present can be undone to. */
  push(scene) {
    this.past.push(this.present);
    if (this.past.length > this.limit) this.past.shift();
    this.present = scene;
    this.future = [];
    return scene;
  }

  /** Replaces the present with no undo step (a drag in progress). */
  replace(scene) {
    this.present = scene;
    return scene;
  }

  get canUndo() {
    return this.past.length > 0;
  }

  get canRedo() {
    return this.future.length > 0;
  }

  /** Steps back; returns the new present. */
  undo() {
    if (this.canUndo) {
      this.future.push(this.present);
      this.present = this.past.pop();
    }
    return this.present;
  }

  /** Steps forward again; returns the new present. */
  redo() {
    if (this.canRedo) {
      this.past.push(this.present);
      this.present = this.future.pop();
    }
    return this.present;
  }
}
