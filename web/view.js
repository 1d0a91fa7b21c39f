// The overhead view: world metres <-> screen pixels, with the robot at the top edge
// (screen down = +x, screen right = +y), pan and zoom, and hit tests. Pure functions.

/** A view fitting `workspace` ({x: [min, max], y: [min, max]}) into width × height pixels. */
export function fitView(workspace, width, height, margin = 24) {
  const spanY = workspace.y[1] - workspace.y[0];
  const spanX = workspace.x[1] - workspace.x[0];
  const scale = Math.max(1e-6, Math.min((width - 2 * margin) / spanY, (height - 2 * margin) / spanX));
  const tx = (width - scale * spanY) / 2 - scale * workspace.y[0];
  const ty = (height - scale * spanX) / 2 - scale * workspace.x[0];
  return { scale, tx, ty };
}

/** Screen pixel of a world point [x, y]. */
export function toScreen(view, point) {
  return [view.tx + view.scale * point[1], view.ty + view.scale * point[0]];
}

/** World point [x, y] of a screen pixel. */
export function toWorld(view, pixel) {
  return [(pixel[1] - view.ty) / view.scale, (pixel[0] - view.tx) / view.scale];
}

/** The view zoomed by `factor` about a screen pixel, which stays put. */
export function zoomAt(view, pixel, factor) {
  const scale = Math.min(1e5, Math.max(10, view.scale * factor));
  const f = scale / view.scale;
  return { scale, tx: pixel[0] - f * (pixel[0] - view.tx), ty: pixel[1] - f * (pixel[1] - view.ty) };
}

/** The view moved by a screen offset. */
export function panBy(view, dx, dy) {
  return { ...view, tx: view.tx + dx, ty: view.ty + dy };
}

/** Axis-aligned footprint {mins: [x, y], maxs: [x, y]} of an object at `center` (default: its own). */
export function footprint(object, center = [object.position[0], object.position[1]]) {
  const yaw = object.yaw || 0;
  const c = Math.abs(Math.cos(yaw));
  const s = Math.abs(Math.sin(yaw));
  const hx = 0.5 * (c * object.size[0] + s * object.size[1]);
  const hy = 0.5 * (s * object.size[0] + c * object.size[1]);
  return { mins: [center[0] - hx, center[1] - hy], maxs: [center[0] + hx, center[1] + hy] };
}

/** Screen rectangle {left, top, width, height} of a world footprint. */
export function screenRect(view, box) {
  const [left, top] = toScreen(view, box.mins);
  const [right, bottom] = toScreen(view, box.maxs);
  return { left, top, width: right - left, height: bottom - top };
}

/** Screen rectangle of the workspace. */
export function workspaceRect(view, workspace) {
  return screenRect(view, { mins: [workspace.x[0], workspace.y[0]], maxs: [workspace.x[1], workspace.y[1]] });
}

/** Id of the topmost object (last drawn) whose footprint holds the pixel, or null. */
export function hitTest(view, objects, pixel, centers = null) {
  for (let i = objects.length - 1; i >= 0; i--) {
    const center = centers ? centers[i] : undefined;
    const r = screenRect(view, footprint(objects[i], center));
    if (pixel[0] >= r.left && pixel[0] <= r.left + r.width && pixel[1] >= r.top && pixel[1] <= r.top + r.height) {
      return objects[i].id;
    }
  }
  return null;
}

/** Screen pixel of an object's resize handle: the footprint's +x +y corner (bottom right). */
export function handlePixel(view, object) {
  return toScreen(view, footprint(object).maxs);
}

/** Whether the pixel is on the object's resize handle. */
export function onHandle(view, object, pixel, tolerance = 7) {
  const [hx, hy] = handlePixel(view, object);
  return Math.abs(pixel[0] - hx) <= tolerance && Math.abs(pixel[1] - hy) <= tolerance;
}
