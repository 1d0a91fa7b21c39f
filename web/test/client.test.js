import { test } from 'node:test';
import assert from 'node:assert/strict';
import { withToken } from '../client.js';

test('the page passes its access token on to the socket', () => {
  assert.equal(withToken('ws://h:1/ws', '?token=ab12'), 'ws://h:1/ws?token=ab12');
  assert.equal(withToken('ws://h:1/ws?x=1', '?a=b&token=a%20b'), 'ws://h:1/ws?x=1&token=a%20b');
  assert.equal(withToken('ws://h:1/ws', ''), 'ws://h:1/ws');
});
