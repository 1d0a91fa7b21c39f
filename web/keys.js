// The page's keyboard shortcuts as a plain function: which action a key press asks for, given
// where the focus is. No DOM: node tests cover it; main.js listens and carries the actions out.

const FIELDS = ['INPUT', 'SELECT', 'TEXTAREA'];

/**
 * The shortcut of a key press, or null: `{ action, preventDefault }` with action one of 'plan'
 * (Enter outside a field or button; in the instruction box too), 'cancel' (Escape, anywhere),
 * and, outside the instruction box and every field: 'execute' (E), 'undo' (Ctrl/⌘+Z), 'redo'
 * (Ctrl/⌘+Shift+Z, Ctrl/⌘+Y), 'play' (space: the replay), 'step-forward' / 'step-back' (→ / ←),
 * 'delete' (Delete, Backspace: the selected object).
 * `event`: its `key`, `ctrlKey`, `metaKey`, `shiftKey`; `focus`: the target's `tagName` and
 * whether it is the instruction box (`inInstruction`).
 */
export function shortcutOf({ key, ctrlKey = false, metaKey = false, shiftKey = false }, { tagName = '', inInstruction = false }) {
  const typing = !inInstruction && FIELDS.includes(tagName);
  const mod = ctrlKey || metaKey;
  const prevented = (action) => ({ action, preventDefault: true });
  if (key === 'Enter' && !typing && tagName !== 'BUTTON') return prevented('plan');
  // Stops what runs: a plan, a landscape, an execution (the arm stops where it is).
  if (key === 'Escape') return { action: 'cancel', preventDefault: false };
  if (typing || inInstruction) return null;
  if (!mod && (key === 'e' || key === 'E')) return prevented('execute');
  if (mod && (key === 'z' || key === 'Z')) return prevented(shiftKey ? 'redo' : 'undo');
  if (mod && key === 'y') return prevented('redo');
  if (key === ' ') return prevented('play');
  if (key === 'ArrowRight') return prevented('step-forward');
  if (key === 'ArrowLeft') return prevented('step-back');
  if (key === 'Delete' || key === 'Backspace') return prevented('delete');
  return null;
}
