import { test } from 'node:test';
import assert from 'node:assert/strict';
import { conceptsLine, stateLine, stillHolds } from '../status-bar.js';
import { recordingBytes, savedLine } from '../record.js';

test('the welcome line counts the concepts and names the untrained ones', () => {
  assert.equal(conceptsLine([{ name: 'left', trained: true }, { name: 'near', trained: true }]), '2 concepts');
  assert.equal(conceptsLine([{ name: 'left', trained: true }, { name: 'near', trained: false }, { name: 'ring', trained: false }]), '3 concepts; not trained yet: near, ring');
  assert.equal(conceptsLine([]), '0 concepts');
});

test('a recording: its bytes from base64, and the line once saved', () => {
  const bytes = recordingBytes(Buffer.from([82, 82, 70, 50, 0, 255]).toString('base64'));
  assert.ok(bytes instanceof Uint8Array);
  assert.deepEqual([...bytes], [82, 82, 70, 50, 0, 255]);
  assert.equal(savedLine(2048, ''), 'saved a Rerun recording (2 KiB); open it with `rerun FILE.rrd`');
  assert.equal(savedLine(10 * 1024 + 700, ' of the plan and its execution'), 'saved a Rerun recording of the plan and its execution (11 KiB); open it with `rerun FILE.rrd`');
});

test('the line said from state: what the page holds now, when the last message is about another state', () => {
  const base = { connected: true, editing: false, plan: null, execution: null, objects: 9 };
  assert.equal(stateLine({ ...base, connected: null }), 'connecting to the server…');
  assert.equal(stateLine({ ...base, connected: false }), 'the server is gone; reconnecting…');
  assert.equal(stateLine(base), 'no plan of this scene (9 objects): type an instruction and press Enter');
  assert.equal(stateLine({ ...base, objects: 1 }), 'no plan of this scene (1 object): type an instruction and press Enter');
  const plan = { running: false, terms: 2, satisfied: 1, moved: ['o1', 'o3'] };
  assert.equal(stateLine({ ...base, plan }), 'plan shown: 1/2 terms satisfied, moves o1, o3');
  assert.equal(stateLine({ ...base, plan: { ...plan, moved: [] } }), 'plan shown: 1/2 terms satisfied, moves nothing');
  assert.equal(stateLine({ ...base, plan: { ...plan, running: true } }), 'planning…');
  assert.equal(stateLine({ ...base, plan, execution: { status: 'running' } }), 'executing the plan in the simulator…');
  assert.equal(stateLine({ ...base, plan, execution: { status: 'done' } }), 'plan shown: 1/2 terms satisfied, moves o1, o3; executed (see Execute)');
  assert.ok(stateLine({ ...base, editing: true, plan }).startsWith('a teach example is on the table'));
});

test('a message holds while the page holds the same scene, plan and execution', () => {
  const scene = { objects: [] };
  const plan = { id: 1 };
  assert.ok(stillHolds([scene, plan, null], [scene, plan, null]));
  assert.ok(!stillHolds([scene, plan, null], [{ objects: [] }, plan, null]), 'an undo or an edit is another scene');
  assert.ok(!stillHolds([scene, plan, null], [scene, null, null]), 'a dropped plan');
  assert.ok(!stillHolds([scene, null, null], [scene, null, { status: 'running' }]), 'an execution started');
});
