// The Execute panel: the tab's last plan carried out in the simulator (`execute`, open or closed
// loop, at a chosen speed), its streamed sim frames, one badge per action report, the closed
// loop's rounds, the terms judged on the executed scene, its replay (play, scrub), and Accept
// executed (the scene the physics left into the editor).

import { badgeOf, executedScene, executeSettings, executionSummary, SPEEDS, newExecution, applyExecuteMessage, shownFrame, togglePlayback, advancePlayback, simTimeLine, roundsLine, termVerdict, runLine, REPLACED_BY_PLAN } from './execution.js';
import { termLabel } from './replay.js';
import { $, setOptions } from './dom.js';

/**
 * Wires the panel. `hooks` are the page's: planDone() (a plan's result is there to execute),
 * plan() (the plan shown: its id, text and terms, which the run keeps), editing(), pauseReplay(), open3d(),
 * setLive(bool) (the 3D view follows every frame), forgetDrawn() (draw the table in full once),
 * markDirty(), updateButtons() (all of the page's), setStatus(text, isError), present(),
 * commit(scene).
 */
export function createExecutionPanel(client, hooks) {
  let execution = null;

  function running() {
    return execution?.status === 'running';
  }

  function canExecute() {
    return hooks.planDone() && !hooks.editing() && !running();
  }

  function start() {
    if (!canExecute()) return;
    const settings = executeSettings({ loop: $('exec-loop').value, speed: $('exec-speed').value, doneIou: $('exec-iou').value, retryRounds: $('exec-rounds').value });
    const plan = hooks.plan();
    // The plan's identity goes with the request: the server refuses any other plan than that.
    const id = client.send('execute', { settings, plan_id: plan.id });
    if (id === null) {
      hooks.setStatus('cannot execute: the server is gone (reconnecting)', true);
      return;
    }
    execution = newExecution(id, settings, plan);
    // The table shows the execution now, not the plan's replay.
    hooks.pauseReplay();
    document.body.dataset.execution = 'running';
    document.body.dataset.simFrames = '0';
    hooks.setStatus(`executing in the simulator at ${settings.speed}×…`);
    hooks.open3d();
    render();
    hooks.updateButtons();
    hooks.markDirty();
  }

  function setRunStatus(status) {
    execution.status = status;
    execution.playing = false;
    document.body.dataset.execution = status;
    hooks.setLive(false);
    render();
    hooks.updateButtons();
    hooks.markDirty();
  }

  function clear() {
    execution = null;
    delete document.body.dataset.execution;
    hooks.setLive(false);
    render();
  }

  /** A new plan starts: a running run of the plan before is cancelled (the server stops it on
   *  the same request) and says so; a finished one goes, as with Discard. */
  function planReplaced() {
    if (!running()) {
      clear();
      return;
    }
    execution.why = REPLACED_BY_PLAN;
    setRunStatus('cancelled');
    hooks.setStatus(`execution ${REPLACED_BY_PLAN}`);
  }

  function onMessage(msg) {
    const ex = execution;
    if (!ex || msg.id !== ex.id) return;
    const what = applyExecuteMessage(ex, msg);
    if (what === 'started') {
      // Draw the table once in full, with the goal's outlines; the frames then slide its boxes.
      hooks.forgetDrawn();
      hooks.setLive(true);
    } else if (what === 'frame') {
      document.body.dataset.simFrames = String(ex.frames.length);
      hooks.setLive(true);
      $('exec-time').textContent = simTimeLine(msg);
      hooks.markDirty();
      return;
    } else if (what === 'done') {
      setRunStatus('done');
      hooks.setStatus(executionSummary(msg.execution, msg.terms));
      return;
    } else if (what === 'cancelled') {
      setRunStatus('cancelled');
      hooks.setStatus('execution cancelled: the arm stopped where it was');
      return;
    }
    render();
    hooks.markDirty();
  }

  function renderBadges() {
    const badges = $('exec-badges');
    badges.replaceChildren();
    let round = 1;
    for (const report of execution?.badges ?? []) {
      if (report.round !== round) {
        round = report.round;
        const mark = document.createElement('span');
        mark.className = 'exec-round';
        mark.textContent = `round ${round}:`;
        badges.appendChild(mark);
      }
      const badge = badgeOf(report);
      const el = document.createElement('span');
      el.className = `exec-badge ${badge.kind}${badge.knocked.length ? ' knocked' : ''}`;
      el.dataset.index = String(report.index);
      el.dataset.outcome = report.outcome;
      el.dataset.pick = report.pick;
      el.textContent = badge.label;
      el.title = badge.title;
      badges.appendChild(el);
    }
  }

  function render() {
    const ex = execution;
    renderBadges();
    $('exec-rounds-info').textContent = roundsLine(ex?.rounds ?? []);
    $('exec-summary').textContent = ex?.result ? executionSummary(ex.result, ex.terms) : runLine(ex);
    const terms = $('exec-terms');
    terms.replaceChildren();
    // Labelled with the run's own plan's terms, never with a plan made after it.
    const planTerms = ex?.planTerms ?? [];
    (ex?.terms ?? []).forEach((t, k) => {
      const verdict = termVerdict(t, planTerms[k] ? termLabel(planTerms[k]) : t.concept);
      const li = document.createElement('li');
      li.append(verdict.line);
      const badge = document.createElement('span');
      badge.className = `badge ${verdict.kind}`;
      badge.textContent = verdict.text;
      badge.title = verdict.title;
      li.appendChild(badge);
      li.dataset.holds = String(t.holds);
      terms.appendChild(li);
    });
    const n = ex?.frames.length ?? 0;
    $('exec-scrub').max = String(Math.max(0, n - 1));
    $('exec-scrub').value = String(ex ? (ex.index < 0 ? n - 1 : ex.index) : 0);
    $('exec-play').textContent = ex?.playing ? 'Pause' : 'Replay';
  }

  /** Puts every object where the physics left it (the objects that fell off the table go). */
  function acceptExecuted() {
    if (!execution?.result) return;
    hooks.commit(executedScene(hooks.present(), execution.result));
    hooks.setStatus('executed scene accepted into the editor (Ctrl+Z undoes it)');
  }

  function showTime() {
    const f = shownFrame(execution);
    if (f) $('exec-time').textContent = simTimeLine(f);
  }

  for (const t of ['execute_started', 'sim_frame', 'action_done', 'execution_round', 'executed', 'cancelled']) client.on(t, onMessage);
  client.on('closed', () => {
    if (!running()) return;
    execution.why = 'the connection to the server closed';
    setRunStatus('failed');
  });
  $('execute').onclick = start;
  $('execute-cancel').onclick = () => client.send('cancel');
  $('accept-executed').onclick = acceptExecuted;
  setOptions($('exec-speed'), SPEEDS.map((v) => ({ value: String(v), text: `${v}×` })));
  $('exec-speed').value = '1';
  const showClosed = () => {
    $('exec-closed-settings').hidden = $('exec-loop').value !== 'closed';
  };
  $('exec-loop').addEventListener('change', showClosed);
  showClosed();
  $('exec-play').onclick = () => {
    if (!execution?.frames.length) return;
    hooks.setLive(togglePlayback(execution));
    render();
  };
  $('exec-scrub').addEventListener('input', () => {
    if (!execution) return;
    execution.playing = false;
    execution.index = Number($('exec-scrub').value);
    showTime();
    render();
    hooks.markDirty();
  });

  return {
    /** The execution shown (newExecution's fields), or null. */
    get execution() {
      return execution;
    },
    running,
    /** Objects move on the table: an execution runs or its replay plays. */
    moving: () => running() || Boolean(execution?.playing),
    /** The sim frame shown, or null. */
    frame: () => shownFrame(execution),
    start,
    clear,
    planReplaced,
    /** One animation frame at `now` ms: a playing replay moves on. */
    tick(now) {
      if (!advancePlayback(execution, now)) return;
      if (!execution.playing) hooks.setLive(false);
      showTime();
      render();
      hooks.markDirty();
    },
    /** An error reply: whether it was about the execution (then it failed). */
    onError(msg) {
      if (!execution || msg.id !== execution.id) return false;
      execution.why = msg.error.message;
      setRunStatus('failed');
      hooks.setStatus(`execution failed: ${msg.error.message}`, true);
      return true;
    },
    updateButtons() {
      const ex = execution;
      $('execute').disabled = !canExecute();
      $('execute').title = hooks.planDone() ? 'Carry the plan out in the simulator (E)' : 'Plan first: Execute carries out the plan';
      $('execute-cancel').disabled = !running();
      $('accept-executed').disabled = !ex?.result;
      $('exec-play').disabled = !ex || running() || ex.frames.length === 0;
      $('exec-scrub').disabled = !ex || running() || ex.frames.length === 0;
    },
  };
}
