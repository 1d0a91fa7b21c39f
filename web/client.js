// The WebSocket client: JSON messages with request ids, replies routed by id and by type.
// When the socket closes, every waiting request fails at once, a request made while it is closed
// fails at once, and the client reconnects (with a growing pause); the server greets each new
// connection with `welcome`.

const OPEN = 1;

/** `url` with the access token of the page's own address (`?token=…`, when the server printed one). */
export function withToken(url, pageSearch = globalThis.location?.search ?? '') {
  const token = new URLSearchParams(pageSearch).get('token');
  if (!token) return url;
  return `${url}${url.includes('?') ? '&' : '?'}token=${encodeURIComponent(token)}`;
}

export class Client {
  /** `options`: `retryMs` (first pause before reconnecting), `maxRetryMs` (longest pause),
   *  `WebSocket` (the constructor, for tests). */
  constructor(url, { retryMs = 500, maxRetryMs = 5000, WebSocket = globalThis.WebSocket } = {}) {
    this.url = withToken(url);
    this.nextId = 1;
    this.handlers = new Map();
    this.waiting = new Map();
    this.socket = null;
    this.retryMs = retryMs;
    this.maxRetryMs = maxRetryMs;
    this.pauseMs = retryMs;
    this.reconnectTimer = null;
    this.stopped = false;
    this.WebSocket = WebSocket;
  }

  /** Closes the socket for good: no reconnecting. */
  close() {
    this.stopped = true;
    clearTimeout(this.reconnectTimer);
    this.reconnectTimer = null;
    this.socket?.close();
  }

  /** Whether the socket is open. */
  get connected() {
    return this.socket?.readyState === OPEN;
  }

  /** Opens the socket; resolves once it is open, rejects if it closes first (a reconnect follows). */
  connect() {
    return new Promise((resolve, reject) => {
      const socket = new this.WebSocket(this.url);
      this.socket = socket;
      let opened = false;
      socket.addEventListener('open', () => {
        opened = true;
        this.pauseMs = this.retryMs;
        this.emit('open', {});
        resolve();
      }, { once: true });
      socket.addEventListener('close', () => {
        if (this.socket !== socket) return;
        this.failWaiting('the server is gone: the connection closed');
        this.emit('closed', {});
        if (!opened) reject(new Error(`cannot connect to ${this.url}`));
        this.scheduleReconnect();
      }, { once: true });
      socket.addEventListener('message', (event) => this.onMessage(event));
    });
  }

  /** Tries to connect again after a pause that doubles up to `maxRetryMs`. */
  scheduleReconnect() {
    if (this.stopped || this.reconnectTimer !== null) return;
    const delayMs = this.pauseMs;
    this.pauseMs = Math.min(this.maxRetryMs, this.pauseMs * 2);
    this.emit('reconnecting', { delayMs });
    this.reconnectTimer = setTimeout(() => {
      this.reconnectTimer = null;
      this.connect().catch(() => {});
    }, delayMs);
  }

  /** Rejects every request still waiting for its reply. */
  failWaiting(message) {
    const waiting = [...this.waiting.values()];
    this.waiting.clear();
    for (const waiter of waiting) waiter.reject(new Error(message));
  }

  onMessage(event) {
    let msg;
    try {
      msg = JSON.parse(event.data);
    } catch {
      return;
    }
    const waiter = msg.id != null ? this.waiting.get(msg.id) : null;
    if (waiter && waiter.types.includes(msg.type)) {
      this.waiting.delete(msg.id);
      waiter.resolve(msg);
    } else if (waiter && msg.type === 'error') {
      this.waiting.delete(msg.id);
      // The server's words for the person where it has them; `kind` says which error it was.
      const err = new Error(msg.error?.human ?? msg.error?.message ?? 'request failed');
      err.kind = msg.error?.kind ?? null;
      waiter.reject(err);
    } else if (waiter && msg.type === 'cancelled') {
      this.waiting.delete(msg.id);
      waiter.reject(new Error('cancelled by a newer request'));
    }
    this.emit(msg.type, msg);
  }

  on(type, handler) {
    if (!this.handlers.has(type)) this.handlers.set(type, []);
    this.handlers.get(type).push(handler);
  }

  emit(type, msg) {
    for (const handler of this.handlers.get(type) ?? []) handler(msg);
  }

  /** Sends a message if the socket is open; returns its id, or null when it could not be sent. */
  send(type, fields = {}) {
    const id = this.nextId++;
    if (!this.connected) return null;
    this.socket.send(JSON.stringify({ type, id, ...fields }));
    return id;
  }

  /** Sends a message and resolves with the reply of one of `replyTypes`; rejects on an error, a
   *  cancellation, or when the socket is closed or closes before the reply. */
  request(type, fields, replyTypes) {
    return new Promise((resolve, reject) => {
      const id = this.send(type, fields);
      if (id === null) {
        reject(new Error('the server is gone: not connected (reconnecting)'));
        return;
      }
      this.waiting.set(id, { resolve, reject, types: replyTypes });
    });
  }
}
