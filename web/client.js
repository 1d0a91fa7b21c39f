// The WebSocket client: JSON messages with request ids, replies routed by id and by type.

/** `url` with the access token of the page's own address (`?token=…`, when the server printed one). */
export function withToken(url, pageSearch = globalThis.location?.search ?? '') {
  const token = new URLSearchParams(pageSearch).get('token');
  if (!token) return url;
  return `${url}${url.includes('?') ? '&' : '?'}token=${encodeURIComponent(token)}`;
}

export class Client {
  constructor(url) {
    this.url = withToken(url);
    this.nextId = 1;
    this.handlers = new Map();
    this.waiting = new Map();
    this.socket = null;
  }

  /** Opens the socket; resolves once it is open. */
  connect() {
    return new Promise((resolve, reject) => {
      const socket = new WebSocket(this.url);
      this.socket = socket;
      socket.addEventListener('open', () => resolve(), { once: true });
      socket.addEventListener('error', () => reject(new Error(`cannot connect to ${this.url}`)), { once: true });
      socket.addEventListener('close', () => this.emit('closed', {}));
      socket.addEventListener('message', (event) => {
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
          waiter.reject(new Error(msg.error?.message ?? 'request failed'));
        } else if (waiter && msg.type === 'cancelled') {
          this.waiting.delete(msg.id);
          waiter.reject(new Error('cancelled by a newer request'));
        }
        this.emit(msg.type, msg);
      });
    });
  }

  on(type, handler) {
    if (!this.handlers.has(type)) this.handlers.set(type, []);
    this.handlers.get(type).push(handler);
  }

  emit(type, msg) {
    for (const handler of this.handlers.get(type) ?? []) handler(msg);
  }

  /** Sends a message; returns its id. */
  send(type, fields = {}) {
    const id = this.nextId++;
    if (this.socket?.readyState === WebSocket.OPEN) this.socket.send(JSON.stringify({ type, id, ...fields }));
    return id;
  }

  /** Sends a message and resolves with the reply of one of `replyTypes` (rejects on an error). */
  request(type, fields, replyTypes) {
    return new Promise((resolve, reject) => {
      const id = this.send(type, fields);
      this.waiting.set(id, { resolve, reject, types: replyTypes });
    });
  }
}
