// The Arm panel (with `srem serve --arm`): the real (or fake) UR arm's live state and arming
// checks; Preview shows exactly what each step sends (URScript, or MoveIt trajectories and gripper commands), the tool path (on the table and in the 3D view) and the
// durations, and moves nothing; Arm (the cell confirmed clear) gives a token bound to that preview
// and this tab for 60 s; Step runs one step, Run all (confirmed again) the rest; Stop is always
// there and is not an emergency stop. Move home previews the way back from wherever a Stop left
// the arm (armed and stepped like any preview); Jog home (fakes only) puts a fake's arm there at
// once. Every line shown is current: the checks are read again after each action, the preview line
// says what ran, the token's time left is counted from its expiry, and every answer is shown whole.
// The page sends ids and confirmations only, never a pose.

const $ = (id) => document.getElementById(id);

/** A one-line account of the arm's status message. */
export function armStatusLine(status) {
  if (!status.connected) return 'not connected (no telemetry)';
  const parts = [`telemetry ${status.age_ms?.toFixed(0) ?? '?'} ms old`];
  const mode = (name, code) => name ?? (code != null ? `code ${code}` : null);
  const robot = mode(status.robot_mode_name, status.robot_mode);
  const safety = mode(status.safety_mode_name, status.safety_mode);
  if (robot) parts.push(`robot mode ${robot}`);
  if (safety) parts.push(`safety mode ${safety}`);
  if (status.tcp_table_m) parts.push(`tool at ${status.tcp_table_m.map((v) => v.toFixed(3)).join(', ')} m`);
  parts.push(status.armed_by ? `armed by ${status.armed_by}` : 'not armed');
  if (status.running_for) parts.push(`running for ${status.running_for}`);
  if (status.n_programs) parts.push(`step ${Math.min(status.next_program + 1, status.n_programs)} of ${status.n_programs}`);
  if (status.fault) parts.push(`FAULT: ${status.fault}`);
  if (!status.scene_known) parts.push('the scene is unknown until seen again');
  return parts.join(' · ');
}

/** The preview's line: its steps, what ran of them (`ran`: the 0-based steps run so far), and
 *  whether the preview is the way home. */
export function previewLine(p, ran) {
  const n = p.programs.length;
  const home = p.programs.every((q) => !q.object_id);
  const parts = [`${home ? 'the way home: ' : ''}${n} step${n === 1 ? '' : 's'}, ${p.total_s.toFixed(1)} s predicted`,
    `calibration residual ${(1000 * p.calibration_residual_m).toFixed(1)} mm`, `digest ${p.digest.slice(0, 12)}…`];
  if (ran.length === 0) parts.push('nothing has moved yet');
  else parts.push(`step${ran.length === 1 ? '' : 's'} ${ran.map((k) => k + 1).join(', ')} ran, ${n - ran.length} left`);
  return parts.join('; ');
}

/** How long a token has left, in words (`null` once it has run out). */
export function tokenLeft(expiresAtMs, nowMs) {
  const left = Math.ceil((expiresAtMs - nowMs) / 1000);
  return left > 0 ? `armed: ${left} s left` : null;
}

/** A one-line account of a calibration being touched. */
export function calibrationLine(session) {
  const touched = session.points.filter((p) => p.robot_m).length;
  const parts = [`${touched} of ${session.points.length} points touched`];
  if (session.max_residual_m != null) {
    parts.push(`largest residual ${(1000 * session.max_residual_m).toFixed(1)} mm`);
    if (session.tilt_deg != null) parts.push(`table tilted ${session.tilt_deg.toFixed(1)}°`);
  }
  parts.push(session.valid ? 'good' : (session.problem ?? 'touch at least 3 to fit'));
  return parts.join(' · ');
}

/** `planDone()` says whether the tab has a plan to preview; `setPath(points|null)` draws the tool
 *  path; `acceptScene(scene)` puts what the fake's table holds into the editor. */
export function createArmPanel(client, { planDone, setPath, acceptScene, setStatus }) {
  const state = { info: null, preview: null, ran: [], token: null, expiresAt: 0, scene: null, busy: false };

  function mark(stage) {
    document.body.dataset.arm = stage;
    update();
  }

  /** The panel's last answer, whole (the status line may shorten it). */
  function say(text, bad = false) {
    $('arm-said').textContent = text;
    $('arm-said').className = bad ? 'bad' : '';
    setStatus(text, bad);
  }

  function update() {
    const connected = Boolean(state.info);
    $('arm-preview').disabled = !connected || state.busy || !planDone();
    $('arm-home').disabled = !connected || state.busy;
    $('arm-enable').disabled = !state.preview || state.busy || !$('arm-cell-clear').checked;
    const left = state.token ? tokenLeft(state.expiresAt, performance.now()) : null;
    if (state.token && !left) tokenEnded('the token expired (60 s): nothing more runs under it; Arm again to go on');
    $('arm-step').disabled = !left || state.busy;
    $('arm-run-all').disabled = !left || state.busy || !state.token?.run_all;
    $('arm-accept').disabled = !state.scene;
    $('arm-token').textContent = left ?? '';
  }

  /** The token is gone (expired, or the server dropped it): say so once, read the checks again. */
  function tokenEnded(why) {
    state.token = null;
    if (document.body.dataset.arm === 'armed' || document.body.dataset.arm === 'ran') {
      say(why);
      mark('disarmed');
      refreshChecks();
    }
  }

  async function ask(type, fields, replies, busy = true) {
    state.busy = busy;
    update();
    try {
      return await client.request(type, fields, replies);
    } catch (err) {
      say(`arm: ${err.message}`, true);
      mark('error');
      refreshChecks();
      return null;
    } finally {
      state.busy = false;
      // Counts the answers, for tests that wait for the next one.
      document.body.dataset.armAnswers = String(Number(document.body.dataset.armAnswers ?? 0) + 1);
      update();
    }
  }

  function showChecks(checks) {
    const list = $('arm-check-list');
    list.replaceChildren();
    for (const c of checks) {
      const li = document.createElement('li');
      li.className = c.ok ? 'ok' : 'bad';
      li.textContent = `${c.ok ? '✓' : '✗'} ${c.name}: ${c.detail}`;
      list.appendChild(li);
    }
  }

  /** Reads every check again (for the preview shown) and lists them, so no line is stale. */
  async function refreshChecks() {
    try {
      const msg = await client.request('arm_status', state.preview ? { digest: state.preview.digest } : {}, ['arm_state']);
      showChecks(msg.checks);
    } catch {
      // The connection dropped: the list stays as it was until the next answer.
    }
  }

  function clearPreview() {
    state.preview = null;
    state.ran = [];
    state.token = null;
    $('arm-preview-info').textContent = '';
    $('arm-script-text').textContent = '';
    setPath(null);
    update();
    // The checks listed judged that preview: read them again.
    if ($('arm-check-list').childElementCount) refreshChecks();
  }

  $('arm-checks').onclick = async () => {
    const msg = await ask('arm_status', state.preview ? { digest: state.preview.digest } : {}, ['arm_state'], false);
    if (msg) showChecks(msg.checks);
  };
  const preview = async (type, what) => {
    const msg = await ask(type, {}, ['arm_preview']);
    if (!msg) return;
    const p = msg.preview;
    state.preview = p;
    state.ran = [];
    state.token = null;
    $('arm-preview-info').textContent = previewLine(p, state.ran);
    $('arm-script-text').textContent = p.programs.map((q) => `# step ${q.index + 1}${q.object_id ? ` (${q.object_id})` : ' (home)'}, ${q.predicted_s.toFixed(1)} s\n${q.script}`).join('\n');
    setPath(p.programs.flatMap((q) => q.path_table_m));
    mark('previewed');
    say(`${what} ready: check the path and what each step sends, confirm the cell is clear, then Arm`);
    refreshChecks();
  };
  $('arm-preview').onclick = () => preview('arm_preview', 'arm preview');
  $('arm-home').onclick = () => preview('arm_home', 'the way home');
  $('arm-jog-home').onclick = async () => {
    const msg = await ask('arm_fake_jog', { index: null }, ['arm_calibration'], false);
    if (!msg) return;
    say('the fake arm was jogged home (a real arm goes home only by Move home, or by hand); preview again');
    refreshChecks();
  };
  $('arm-cell-clear').addEventListener('change', update);
  $('arm-enable').onclick = async () => {
    if (!state.preview) return;
    const runAll = $('arm-run-all-confirm').checked;
    const msg = await ask('arm_enable', { digest: state.preview.digest, cell_clear: $('arm-cell-clear').checked, run_all: runAll }, ['arm_armed']);
    if (!msg) return;
    state.token = msg.token;
    state.expiresAt = performance.now() + 1000 * msg.token.expires_in_s;
    mark('armed');
    say(`armed (the token lasts ${msg.token.expires_in_s.toFixed(0)} s): Step runs one step${runAll ? ', Run all the rest' : ''}`);
    refreshChecks();
  };
  const run = async (all) => {
    if (!state.token) return;
    if (all && !window.confirm('Run ALL remaining steps without stopping between them?')) return;
    mark('running');
    const msg = await ask('arm_run', { token: state.token.token, all }, ['arm_ran']);
    if (!msg) return;
    state.scene = msg.scene ?? null;
    state.ran.push(...msg.report.completed);
    if (state.preview) $('arm-preview-info').textContent = previewLine(state.preview, state.ran);
    if (msg.report.remaining === 0) state.token = null;
    mark('ran');
    say(`the arm ran step${msg.report.completed.length === 1 ? '' : 's'} ${msg.report.completed.map((k) => k + 1).join(', ')}; ${msg.report.remaining} left${msg.scene ? '' : '; the scene is unknown until seen again'}`);
    refreshChecks();
  };
  $('arm-step').onclick = () => run(false);
  $('arm-run-all').onclick = () => run(true);
  $('arm-stop').onclick = async () => {
    // Never disabled while connected, never waits for a run to end.
    const msg = await ask('arm_stop', {}, ['arm_stopped'], false);
    if (msg) {
      state.token = null;
      mark('stopped');
      say('the arm was told to stop (a program stop or a cancelled goal, not an emergency stop); to go on from where it stopped, press Move home');
      refreshChecks();
    }
  };
  const fmt = (v) => (v ? v.map((x) => x.toFixed(4)).join(', ') : '–');
  function showCalibration(session, saved) {
    const body = $('arm-calib-table').querySelector('tbody');
    body.replaceChildren();
    session.points.forEach((p, index) => {
      const tr = document.createElement('tr');
      for (const text of [String(index + 1), fmt(p.table_m), fmt(p.robot_m), p.residual_m == null ? '–' : `${(1000 * p.residual_m).toFixed(1)} mm`]) {
        const td = document.createElement('td');
        td.textContent = text;
        tr.appendChild(td);
      }
      const td = document.createElement('td');
      if (state.info?.kind.startsWith('fake')) {
        const jog = document.createElement('button');
        jog.textContent = 'Jog here';
        jog.title = 'Move the fake arm\'s tool onto this point (a real arm is moved by hand)';
        jog.onclick = () => calibrationAsk('arm_fake_jog', { index });
        td.appendChild(jog);
      }
      const touch = document.createElement('button');
      touch.textContent = 'Touch';
      touch.className = 'arm-touch';
      touch.title = 'Record where the tool is now as touching this point';
      touch.onclick = () => calibrationAsk('arm_touch', { index });
      td.appendChild(touch);
      tr.appendChild(td);
      body.appendChild(tr);
    });
    $('arm-calib-fit').textContent = calibrationLine(session) + (saved ? ` · ${saved}` : '');
    // Counts the answers, for tests that wait for the next one.
    document.body.dataset.armCalib = String(Number(document.body.dataset.armCalib ?? 0) + 1);
    $('arm-calib-save').disabled = !session.valid;
  }
  async function calibrationAsk(type, fields) {
    const msg = await ask(type, fields, ['arm_calibration'], false);
    if (!msg) return;
    showCalibration(msg.session, msg.saved);
    // A touch or a jog disarms; a save voids the preview (below): the checks follow.
    if (!msg.saved && $('arm-check-list').childElementCount) refreshChecks();
    if (msg.saved) {
      clearPreview();
      mark('calibrated');
      say(`calibration saved: ${msg.saved}; preview again`);
    }
  }
  $('arm-calibration').addEventListener('toggle', () => {
    if ($('arm-calibration').open) calibrationAsk('arm_calibration', {});
  });
  $('arm-calib-save').onclick = () => calibrationAsk('arm_calibration_save', {});
  $('arm-accept').onclick = () => {
    if (state.scene) acceptScene(structuredClone(state.scene));
  };
  setInterval(update, 500);

  client.on('arm_state', (msg) => {
    if (!state.info) return;
    $('arm-status').textContent = armStatusLine(msg.status);
    if (msg.status.armed_by == null && state.token && !state.busy) {
      tokenEnded(performance.now() >= state.expiresAt - 1000
        ? 'the token expired (60 s): nothing more runs under it; Arm again to go on'
        : `the server dropped the token${msg.status.fault ? ` (${msg.status.fault})` : ''}: Arm again to go on`);
      update();
    }
  });

  return {
    /** The welcome's `arm`: shows the panel when the server drives one. */
    welcome(info) {
      state.info = info;
      $('arm-panel').hidden = !info;
      if (info) $('arm-kind').textContent = info.description;
      // Jog home exists only for a fake: the server refuses it for a real arm either way.
      $('arm-jog-home').hidden = !info?.kind.startsWith('fake');
      update();
    },
    /** The scene or the plan changed: the server voided the preview and the token. */
    planChanged() {
      if (state.preview) clearPreview();
      else update();
    },
  };
}
