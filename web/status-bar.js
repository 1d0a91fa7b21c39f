// The status line in the top bar and the connection's marks on <body>: what the page last did or
// why it could not, while that is still what the page holds, else a line said from the page's
// state; every message whole in a log a click on the line opens; `data-connection` (open or
// closed) and `data-reconnects` (how many times a new connection greeted a page that had a scene
// already).

import { $ } from './dom.js';

/** How many messages the log keeps, newest first. */
const LOG_LENGTH = 50;

/** The status line of the welcome: how many concepts, and which are not trained yet. */
export function conceptsLine(concepts) {
  const untrained = concepts.filter((c) => !c.trained).map((c) => c.name);
  return `${concepts.length} concepts${untrained.length ? `; not trained yet: ${untrained.join(', ')}` : ''}`;
}

/**
 * The line said from what the page holds, for when the last message is about a state the page
 * has left (Undo after "goal accepted", a scene edit after "plan done"). `facts`: connected
 * (null before the first connection),
 * editing (a teach example is open), plan (null, or {running, terms, satisfied, moved}),
 * execution (null, or {status}), objects (how many are on the table).
 */
export function stateLine(facts) {
  if (facts.connected === null) return 'connecting to the server…';
  if (!facts.connected) return 'the server is gone; reconnecting…';
  if (facts.editing) return 'a teach example is on the table ("Back to scene" puts the tab\'s scene back)';
  if (facts.execution?.status === 'running') return 'executing the plan in the simulator…';
  const plan = facts.plan;
  if (plan?.running) return 'planning…';
  if (plan) {
    const executed = facts.execution?.status === 'done' ? '; executed (see Execute)' : '';
    return `plan shown: ${plan.satisfied}/${plan.terms} terms satisfied, moves ${plan.moved.join(', ') || 'nothing'}${executed}`;
  }
  return `no plan of this scene (${facts.objects} object${facts.objects === 1 ? '' : 's'}): type an instruction and press Enter`;
}

/** Whether a message said at `then` (the page's state then, as `key` gives it) still holds `now`. */
export function stillHolds(then, now) {
  return then.length === now.length && then.every((v, k) => v === now[k]);
}

/**
 * Wires the status line. `hooks` are the page's: key() (the objects a message is about: the
 * scene shown, the plan, the execution; a message holds while they are the same) and facts()
 * (what stateLine says from).
 */
export function createStatusBar(client, hooks) {
  // The message shown and the page's state when it was said (null: the line is said from state).
  let message = null;
  let connected = null;
  const log = [];

  function show(text, isError) {
    const el = $('status');
    if (el.textContent === text && el.classList.contains('error') === isError) return;
    el.textContent = text;
    el.title = `${text}\n(click: every message so far)`;
    el.classList.toggle('error', isError);
  }

  function renderLog() {
    const list = $('status-log');
    list.replaceChildren();
    for (const entry of log) {
      const li = document.createElement('li');
      li.className = entry.isError ? 'error' : '';
      const time = document.createElement('time');
      time.textContent = entry.time;
      li.append(time, document.createTextNode(` ${entry.text}`));
      list.appendChild(li);
    }
  }

  /** Shows `text` in the status line (red when `isError`) while the page holds what it is about. */
  function set(text, isError = false) {
    message = { text, isError, key: hooks.key() };
    show(text, isError);
    log.unshift({ text, isError, time: new Date().toLocaleTimeString() });
    log.length = Math.min(log.length, LOG_LENGTH);
    if (!$('status-log').hidden) renderLog();
  }

  /** Runs `action`; then shows `done(result)`, or the error it threw. */
  async function withStatus(action, done) {
    try {
      const result = await action();
      if (done) set(done(result));
    } catch (err) {
      set(err.message, true);
    }
  }

  /** Once a frame: a message about a state the page has left gives way to the state's own line. */
  function follow() {
    if (message && !stillHolds(message.key, hooks.key())) message = null;
    if (!message) show(stateLine({ ...hooks.facts(), connected }), connected === false);
    requestAnimationFrame(follow);
  }

  $('status').addEventListener('click', () => {
    const list = $('status-log');
    list.hidden = !list.hidden;
    if (!list.hidden) renderLog();
  });
  client.on('open', () => {
    connected = true;
    document.body.dataset.connection = 'open';
  });
  client.on('closed', () => {
    connected = false;
    document.body.dataset.connection = 'closed';
    set('the server is gone; reconnecting…', true);
  });
  requestAnimationFrame(follow);

  return {
    set,
    withStatus,
    /** A new connection greeted the page again: it says so and counts it. */
    reconnected() {
      set('reconnected to the server');
      document.body.dataset.reconnects = String(Number(document.body.dataset.reconnects ?? 0) + 1);
    },
  };
}
