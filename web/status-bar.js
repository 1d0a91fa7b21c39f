// The status line in the top bar and the connection's marks on <body>: what the page last did or
// why it could not, `data-connection` (open or closed) and `data-reconnects` (how many times a new
// connection greeted a page that had a scene already).

import { $ } from './dom.js';

/** The status line of the welcome: how many concepts, and which are not trained yet. */
export function conceptsLine(concepts) {
  const untrained = concepts.filter((c) => !c.trained).map((c) => c.name);
  return `${concepts.length} concepts${untrained.length ? `; not trained yet: ${untrained.join(', ')}` : ''}`;
}

export function createStatusBar(client) {
  /** Shows `text` in the status line, red when `isError`. */
  function set(text, isError = false) {
    const el = $('status');
    el.textContent = text;
    el.title = text;
    el.classList.toggle('error', isError);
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

  client.on('open', () => {
    document.body.dataset.connection = 'open';
  });
  client.on('closed', () => {
    document.body.dataset.connection = 'closed';
    set('the server is gone; reconnecting…', true);
  });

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
