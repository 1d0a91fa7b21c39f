// Record .rrd: the plan shown (or the instruction with the current settings) planned again on the
// server with the same settings and seed, so the same frames, and downloaded as a Rerun recording;
// once an execution is done, the plan and its execution together.

import { $, download } from './dom.js';

/** The bytes of a `recording` reply's base64 `.rrd`. */
export function recordingBytes(rrdBase64) {
  return Uint8Array.from(atob(rrdBase64), (c) => c.charCodeAt(0));
}

/** The status line once a recording of `nBytes` is saved; `what` says what it holds. */
export function savedLine(nBytes, what) {
  return `saved a Rerun recording${what} (${(nBytes / 1024).toFixed(0)} KiB); open it with \`rerun FILE.rrd\``;
}

/**
 * Wires the Record button. `hooks` are the page's: executed() (an execution is done), toRecord()
 * (the plan request to record, `{ text, settings }`, or null when none may go: the status says
 * why), setStatus(text, isError), withStatus(action, done).
 */
export function createRecorder(client, hooks) {
  function save(msg) {
    const bytes = recordingBytes(msg.rrd_base64);
    download(new Blob([bytes], { type: 'application/octet-stream' }), msg.file_name);
    return bytes.length;
  }

  function recordPlan() {
    const request = hooks.toRecord();
    if (!request) return;
    hooks.withStatus(async () => {
      hooks.setStatus('recording…');
      return save(await client.request('record_plan', request, ['recording']));
    }, (n) => savedLine(n, ''));
  }

  function recordExecution() {
    hooks.withStatus(async () => {
      hooks.setStatus('recording the execution…');
      return save(await client.request('record_execution', {}, ['recording']));
    }, (n) => savedLine(n, ' of the plan and its execution'));
  }

  $('record').onclick = () => (hooks.executed() ? recordExecution() : recordPlan());
}
