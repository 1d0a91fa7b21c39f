// Browser steps of the page's runs (issue 33, items 1, 2 and 12): an execution belongs to the
// plan it started from (a new plan cancels it and says so; its terms are never judged by another
// plan's labels; never two Accept buttons for two plans), the page keeps drawing and answering
// Cancel during the largest plan the caps allow (frames drawn per second and Cancel's latency,
// measured), and the replay plays at the speed picked, with a button that tells the truth.
//
// Each step takes `ctx = { check, url }` (e2e.mjs's check and the server's address) and a page.

const INSTRUCTION_A = 'put the red cube left of the blue bowl';
const INSTRUCTION_B = 'put the yellow ring in front of the green bowl';

/** Opens the page fresh at `url` and waits until it has its scene. */
async function openPage(page, url) {
  await page.goto(url);
  await page.waitForSelector('body[data-ready="1"]', { timeout: 20000 });
}

/** Types `text`, waits for its parse, plans it with the Plan button and waits until it is done
 *  and its replay has played to the end. */
async function planText(page, text) {
  await page.fill('#instruction', text);
  await page.waitForFunction((t) => window.srem.state.parsed?.text === t && document.querySelector('#parse-tree li .concept'), text, { timeout: 10000 });
  await page.click('#plan');
  await page.waitForSelector('body[data-plan="done"]', { timeout: 120000 });
  await page.waitForFunction(() => document.getElementById('play').textContent === 'Play', null, { timeout: 60000 });
}

/** The labels of the plan shown's terms, as the page writes them (concept(subjects | references)). */
function planLabels(page) {
  return page.evaluate(() => (window.srem.state.plan?.terms ?? []).map((t) => (t.kind === 'shape' ? `${t.concept}(${t.members.join(', ')})` : `${t.concept}(${t.subjects.join(', ')} | ${t.references.join(', ')})`)));
}

/** The term labels the Execute panel's verdicts start with. */
function executedLabels(page) {
  return page.$$eval('#exec-terms li', (lis) => lis.map((li) => li.textContent.split(':')[0]));
}

/** Whether both Accept buttons are on at once (Accept goal and Accept executed scene). */
function bothAccepts(page) {
  return page.evaluate(() => !document.getElementById('accept').disabled && !document.getElementById('accept-executed').disabled);
}

// Item 1: plan A, Execute, plan B while A runs. The run is A's: B cancels it and the page says so;
// what the Execute panel shows is never judged by B's terms, and the two Accept buttons are never
// both on. Executing again then carries out B, and its verdicts are B's.
export async function onePlanPerRunStep(page, { check, url }) {
  await openPage(page, url);
  await planText(page, INSTRUCTION_A);
  const labelsA = await planLabels(page);
  await page.selectOption('#exec-speed', '0.5');
  await page.click('#execute');
  await page.waitForFunction(() => Number(document.body.dataset.simFrames ?? 0) >= 3, null, { timeout: 30000 });
  await planText(page, INSTRUCTION_B);
  const labelsB = await planLabels(page);
  check(JSON.stringify(labelsA) !== JSON.stringify(labelsB), `plans A (${labelsA.join(', ')}) and B (${labelsB.join(', ')}) have different terms`);
  // A's run ends one way or the other: wait for it.
  await page.waitForFunction(() => document.body.dataset.execution !== 'running', null, { timeout: 180000 });
  const shown = await executedLabels(page);
  check(shown.every((l) => labelsA.includes(l)), `the Execute panel judges no term of plan B on plan A's run (it shows: ${shown.join(', ') || 'none'})`);
  check(!(await bothAccepts(page)), 'Accept goal and Accept executed scene are never both on');
  const status = await page.textContent('#status');
  const summary = await page.textContent('#exec-summary');
  check((await page.getAttribute('body', 'data-execution')) === 'cancelled' && /new plan/.test(summary), `the new plan cancelled plan A's run and the panel says so ("${summary}"; status "${status}")`);
  await page.selectOption('#exec-speed', '8');
  await page.click('#execute');
  await page.waitForSelector('body[data-execution="done"]', { timeout: 180000 });
  const shownB = await executedLabels(page);
  check(JSON.stringify(shownB) === JSON.stringify(labelsB), `executing again carries out plan B, judged by B's terms (${shownB.join(', ')})`);
  const ids = await page.evaluate(() => ({ run: window.srem.state.execution.planId, plan: window.srem.state.plan.id }));
  check(ids.run === ids.plan, `the run names the plan it carried out (plan request ${ids.run}; the plan shown is ${ids.plan})`);
  check(!(await page.isDisabled('#accept-executed')), 'Accept executed scene is on for the run of the plan shown');
}

/** The sampler settings at the server's caps. */
const AT_THE_CAPS = { steps: 2000, chains: 64 };

/** Types `settings` (field name to value) into the Plan panel's settings. */
async function fillSettings(page, settings) {
  for (const [field, value] of Object.entries(settings)) await page.fill(`#set-${field}`, String(value));
}

/** A scene of 64 objects (the cap): 15 red cubes to put in a circle among 49 others. */
function crowdedScene() {
  const objects = [];
  const kinds = [['blue', 'cube'], ['green', 'cylinder'], ['yellow', 'cube'], ['purple', 'cylinder']];
  for (let i = 0; i < 8; i++) {
    for (let j = 0; j < 8; j++) {
      const k = objects.length;
      const [color, category] = k < 15 ? ['red', 'cube'] : kinds[k % kinds.length];
      objects.push({ id: `b${k + 1}`, category, color, size: [0.03, 0.03, 0.03], position: [0.28 + 0.063 * i, -0.46 + 0.131 * j, 0.015], yaw: 0 });
    }
  }
  return { version: 1, workspace: { x: [0.25, 0.75], y: [-0.5, 0.5] }, objects };
}

// Item 2: the largest plan the caps allow (2000 steps × 64 chains; 15 members and one term on 64
// objects: steps × chains × (movable + terms) = 2,048,000 of the 2²¹ allowed). While it samples, the
// page draws at least 30 frames a second (requestAnimationFrame callbacks counted over 2 s), and a
// click on Cancel shows the plan cancelled within 100 ms (from the click's event time to the first
// animation frame after the page says so). Then a 2000-step, 64-chain plan run to its end: its
// frame rate from the click on Plan through its trajectory and 2 s of replay is reported, and no
// frame waits half a second.
export async function responsivenessStep(page, { check, url }) {
  await openPage(page, url);
  const scene = crowdedScene();
  await page.setInputFiles('#scene-upload', { name: 'crowded.scene.json', mimeType: 'application/json', buffer: Buffer.from(JSON.stringify(scene)) });
  await page.waitForFunction(() => document.querySelectorAll('#table g.obj').length === 64, null, { timeout: 10000 });
  await fillSettings(page, AT_THE_CAPS);
  await page.fill('#instruction', 'rearrange red cubes into a circle');
  await page.waitForFunction(() => [...document.querySelectorAll('#parse-tree .concept')].some((e) => e.textContent === 'circle'), null, { timeout: 10000 });
  await page.click('#plan');
  await page.waitForFunction(() => Number(document.body.dataset.liveFrames ?? 0) >= 2, null, { timeout: 60000 });
  const drawn = await page.evaluate(async () => {
    let n = 0;
    let longest = 0;
    let last = performance.now();
    const t0 = last;
    await new Promise((done) => {
      const count = (now) => {
        n += 1;
        longest = Math.max(longest, now - last);
        last = now;
        if (now - t0 < 2000) requestAnimationFrame(count);
        else done();
      };
      requestAnimationFrame(count);
    });
    return { fps: (n * 1000) / (last - t0), longestMs: longest, live: Number(document.body.dataset.liveFrames), running: document.body.dataset.plan === 'running' };
  });
  console.log(`# largest plan: ${drawn.fps.toFixed(1)} animation frames a second while sampling, longest gap ${drawn.longestMs.toFixed(0)} ms, ${drawn.live} live frames so far`);
  check(drawn.running, 'the largest plan the caps allow is still sampling after the 2 s window');
  check(drawn.fps >= 30, `the page draws at least 30 frames a second while it samples (${drawn.fps.toFixed(1)})`);
  await page.evaluate(() => {
    const seen = { clickAt: null, shownAt: null };
    window.cancelTiming = seen;
    // The click's own time: when the browser took the button's release, however long the page
    // then took to run its handler.
    document.getElementById('cancel').addEventListener('click', (e) => {
      seen.clickAt = e.timeStamp;
    }, { once: true, capture: true });
    new MutationObserver((_, observer) => {
      if (document.body.dataset.plan === 'running') return;
      observer.disconnect();
      // The frame that shows it: its callback runs just before that frame is painted.
      requestAnimationFrame(() => {
        seen.shownAt = performance.now();
      });
    }).observe(document.body, { attributes: true, attributeFilter: ['data-plan'] });
  });
  await page.click('#cancel');
  await page.waitForFunction(() => window.cancelTiming.shownAt !== null, null, { timeout: 60000 });
  const { clickAt, shownAt, status } = await page.evaluate(() => ({ ...window.cancelTiming, status: document.getElementById('status').textContent }));
  const latencyMs = shownAt - clickAt;
  console.log(`# largest plan: Cancel shown ${latencyMs.toFixed(0)} ms after the click ("${status}")`);
  check(status.includes('cancelled'), `Cancel cancels the plan ("${status}")`);
  check(latencyMs <= 100, `the page shows the plan cancelled within 100 ms of the click (${latencyMs.toFixed(0)} ms)`);

  // A plan at the caps that runs to its end on the default scene: the page keeps drawing through
  // the sampling, the 2000 frames of the trajectory arriving and the replay that follows.
  await openPage(page, url);
  await fillSettings(page, AT_THE_CAPS);
  await page.fill('#instruction', INSTRUCTION_A);
  await page.waitForSelector('#parse-tree li .concept', { timeout: 10000 });
  await page.evaluate(() => {
    const counted = { n: 0, longestMs: 0, t0: performance.now(), last: performance.now() };
    window.framesCounted = counted;
    const count = () => {
      const now = performance.now();
      counted.n += 1;
      counted.longestMs = Math.max(counted.longestMs, now - counted.last);
      counted.last = now;
      if (!counted.stop) requestAnimationFrame(count);
    };
    requestAnimationFrame(count);
  });
  await page.click('#plan');
  await page.waitForSelector('body[data-plan="done"]', { timeout: 120000 });
  await page.waitForTimeout(2000);
  const whole = await page.evaluate(() => {
    const c = window.framesCounted;
    c.stop = true;
    return { fps: (c.n * 1000) / (c.last - c.t0), longestMs: c.longestMs, seconds: (c.last - c.t0) / 1000 };
  });
  console.log(`# a 2000-step, 64-chain plan to its end: ${whole.fps.toFixed(1)} animation frames a second over ${whole.seconds.toFixed(1)} s (sampling, trajectory, 2 s of replay), longest gap ${whole.longestMs.toFixed(0)} ms`);
  // The frame rate here is what the machine allows (painting the table under the landscape is
  // most of a frame): reported, not bounded. What is bounded is that the page never stops.
  check(whole.longestMs < 500, `the page never stops drawing for half a second through a whole plan at the caps (longest gap ${whole.longestMs.toFixed(0)} ms)`);
}

// Item 12: the replay plays at the speed the person picks (100 steps at 50 steps a second: about
// 2 s, whatever the page's frame rate), its button reads Pause exactly while it moves, and an
// execution that takes the table leaves it paused with its button saying so.
export async function replaySpeedStep(page, { check, url }) {
  await openPage(page, url);
  await fillSettings(page, { steps: 100 });
  await planText(page, INSTRUCTION_A);
  check(await page.isVisible('#replay-speed'), 'the replay has a speed control');
  await page.selectOption('#replay-speed', '50');
  const played = await page.evaluate(async () => {
    const play = document.getElementById('play');
    const state = window.srem.state;
    const t0 = performance.now();
    play.click();
    let lie = null;
    let lastIndex = -1;
    let lastMoved = t0;
    while (performance.now() - t0 < 15000) {
      await new Promise((r) => requestAnimationFrame(r));
      const now = performance.now();
      if (state.replay.index !== lastIndex) {
        lastIndex = state.replay.index;
        lastMoved = now;
      }
      // The button says Pause only while the replay moves: never still for 500 ms under "Pause".
      if (play.textContent === 'Pause' && now - lastMoved > 500) lie = `"Pause" while still at step ${lastIndex}`;
      if (play.textContent === 'Play') break;
    }
    return { seconds: (performance.now() - t0) / 1000, index: state.replay.index, length: state.replay.length, label: play.textContent, lie };
  });
  console.log(`# replay: ${played.length} steps in ${played.seconds.toFixed(2)} s at 50 steps/s`);
  check(played.lie === null, `the Play button tells the truth while the replay plays${played.lie ? ` (${played.lie})` : ''}`);
  check(played.index === played.length - 1 && played.label === 'Play', `the replay reaches its last step and the button reads Play again (${played.index + 1} of ${played.length})`);
  check(played.seconds > 1.5 && played.seconds < 3, `100 steps at 50 steps a second take about 2 s (${played.seconds.toFixed(2)} s)`);
  // Playing when an execution starts: the execution takes the table and the replay stops, saying so.
  await page.selectOption('#replay-speed', '10');
  await page.click('#play');
  await page.waitForFunction(() => window.srem.state.replay.playing, null, { timeout: 5000 });
  await page.selectOption('#exec-speed', '0.5');
  await page.click('#execute');
  await page.waitForSelector('body[data-execution="running"]', { timeout: 10000 });
  const during = await page.evaluate(async () => {
    const before = window.srem.state.replay.index;
    await new Promise((r) => setTimeout(r, 700));
    return { moved: window.srem.state.replay.index !== before, label: document.getElementById('play').textContent, disabled: document.getElementById('play').disabled };
  });
  check(during.moved || during.label === 'Play', `during an execution the replay button reads "${during.label}" and the replay ${during.moved ? 'moves' : 'stands still'}`);
  check(during.disabled, 'during an execution the plan replay waits (its Play button is off: the table shows the arm)');
  await page.click('#execute-cancel');
  await page.waitForSelector('body[data-execution="cancelled"]', { timeout: 20000 });
  const summary = await page.textContent('#exec-summary');
  check(!summary.includes('…'), `a cancelled execution reads as ended, not as working ("${summary}")`);
  check(!(await page.isDisabled('#play')), 'after the execution the replay can play again');
}
