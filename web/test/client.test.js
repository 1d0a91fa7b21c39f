import test from 'node:test';
import assert from 'node:assert/strict';

import { Client, withToken } from '../client.js';

/** A stand-in for the browser's WebSocket: the test opens, answers and closes it. */
class FakeSocket {
  static made = [];

  constructor(url) {
    this.url = url;
    this.readyState = 0;
    this.sent = [];
    this.listeners = new Map();
    FakeSocket.made.push(this);
  }

  addEventListener(type, handler, options = {}) {
    if (!this.listeners.has(type)) this.listeners.set(type, []);
    this.listeners.get(type).push({ handler, once: Boolean(options.once) });
  }

  fire(type, event = {}) {
    const list = this.listeners.get(type) ?? [];
    this.listeners.set(type, list.filter((l) => !l.once));
    for (const l of list) l.handler(event);
  }

  send(text) {
    this.sent.push(JSON.parse(text));
  }

  open() {
    this.readyState = 1;
    this.fire('open');
  }

  reply(msg) {
    this.fire('message', { data: JSON.stringify(msg) });
  }

  close() {
    this.readyState = 3;
    this.fire('close');
  }
}

const wait = (ms) => new Promise((resolve) => setTimeout(resolve, ms));

test('a request resolves with its reply, and fails at once when the socket closes', async () => {
  FakeSocket.made = [];
  const client = new Client('ws://test/ws', { WebSocket: FakeSocket, retryMs: 1, maxRetryMs: 4 });
  const connected = client.connect();
  FakeSocket.made[0].open();
  await connected;
  const first = client.request('list_scenes', {}, ['scenes']);
  const sent = FakeSocket.made[0].sent[0];
  FakeSocket.made[0].reply({ type: 'scenes', id: sent.id, names: ['a'] });
  assert.deepEqual((await first).names, ['a']);

  const closed = [];
  client.on('closed', () => closed.push(true));
  const pending = client.request('open_scene', { name: 'a' }, ['scene']);
  FakeSocket.made[0].close();
  await assert.rejects(pending, /the server is gone/);
  assert.equal(closed.length, 1, 'the page hears that the server is gone');
  // While closed, a request fails at once instead of waiting forever.
  await assert.rejects(client.request('list_scenes', {}, ['scenes']), /the server is gone/);
  assert.equal(client.send('cancel'), null, 'nothing is sent while closed');
  client.close();
});

test('the client reconnects after a close, with a growing pause, and works again', async () => {
  FakeSocket.made = [];
  const client = new Client('ws://test/ws', { WebSocket: FakeSocket, retryMs: 1, maxRetryMs: 4 });
  const pauses = [];
  client.on('reconnecting', (msg) => pauses.push(msg.delayMs));
  const connected = client.connect();
  FakeSocket.made[0].open();
  await connected;
  FakeSocket.made[0].close();
  await wait(20);
  assert.equal(FakeSocket.made.length, 2, 'a second socket was opened');
  // That attempt fails too: the next pause is longer.
  FakeSocket.made[1].close();
  await wait(20);
  assert.equal(FakeSocket.made.length, 3);
  assert.deepEqual(pauses.slice(0, 2), [1, 2]);
  FakeSocket.made[2].open();
  assert.ok(client.connected);
  const reply = client.request('list_scenes', {}, ['scenes']);
  FakeSocket.made[2].reply({ type: 'scenes', id: FakeSocket.made[2].sent[0].id, names: [] });
  assert.deepEqual((await reply).names, []);
  client.close();
});

test('the page passes its access token on to the socket', () => {
  assert.equal(withToken('ws://h:1/ws', '?token=ab12'), 'ws://h:1/ws?token=ab12');
  assert.equal(withToken('ws://h:1/ws?x=1', '?a=b&token=a%20b'), 'ws://h:1/ws?x=1&token=a%20b');
  assert.equal(withToken('ws://h:1/ws', ''), 'ws://h:1/ws');
});
