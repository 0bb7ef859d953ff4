// @ts-check
// The websocket to the server: JSON text messages both ways, binary chunk frames from the
// server, and reconnection with back-off when the socket drops. The socket lives in a worker
// (socket-worker.js) where the browser allows one, so that frames are read while the page
// draws; the handlers see the same messages in the same order either way.

import { decodeChunkFrame } from './chunk-frame.js';

/** @typedef {'connecting' | 'open' | 'closed'} Status */
/** @typedef {{code: number, reason: string}} Close how the socket closed (the close frame's code and reason) */
/**
 * @typedef {object} Handlers
 * @property {(msg: import('./protocol.js').Hello) => void} onHello
 * @property {(msg: import('./protocol.js').RunMessage, text: string) => void} onMessage gets the
 *   parsed message and its text (for exact number texts)
 * @property {(chunk: import('./chunk-frame.js').Chunk) => void} onChunk
 * @property {(status: Status, close: Close | null) => void} [onStatus] `close` is the last close
 *   since the socket was last open: the server's reason stays while reconnecting fails
 */
/** @typedef {import('./socket-worker.js').Item} Item */

export class Connection {
  /**
   * @param {string} url ws:// or wss:// URL of /ws
   * @param {Handlers} handlers
   */
  constructor(url, handlers) {
    this.url = url;
    this.handlers = handlers;
    /** @type {WebSocket | null} */
    this.ws = null;
    this.retryMs = 500;
    /** @type {Worker | null} */
    this.worker = null;
    /** @type {Status} */
    this.status = 'connecting';
    /** @type {Close | null} */
    this.lastClose = null;
    try {
      this.worker = new Worker(new URL('./socket-worker.js', import.meta.url), { type: 'module' });
    } catch (e) {
      console.warn('socket worker unavailable, reading the socket on the page', e);
    }
    if (this.worker) {
      this.worker.onmessage = (ev) => this.takeBatch(/** @type {{items: Item[]}} */ (ev.data).items);
      // A worker script that fails to load leaves the page on its own socket.
      this.worker.onerror = (ev) => {
        ev.preventDefault?.();
        if (this.status === 'open' || !this.worker) return;
        console.warn('socket worker failed, reading the socket on the page', ev.message ?? '');
        this.worker.terminate();
        this.worker = null;
        this.open();
      };
      this.worker.postMessage({ type: 'open', url: new URL(url, location.href).href });
    } else {
      this.open();
    }
  }

  /**
   * One batch from the worker: every item in order, then a request for the next batch.
   * @param {Item[]} items
   */
  takeBatch(items) {
    for (const item of items) {
      // An exception in one handler must not lose the messages after it; it still surfaces
      // as an uncaught error, as it would from a socket event handler.
      try {
        if (item.kind === 'status') this.setStatus(item.status, item.close);
        else if (item.kind === 'text') this.takeText(item.text);
        else if (item.kind === 'chunk') this.handlers.onChunk(item.chunk);
        else if (item.kind === 'bad-chunk') console.error('bad chunk frame', item.message);
      } catch (e) {
        setTimeout(() => {
          throw e;
        });
      }
    }
    this.worker?.postMessage({ type: 'ack' });
  }

  /**
   * @param {Status} status
   * @param {Close} [close] with 'closed': the close frame's code and reason
   */
  setStatus(status, close) {
    this.status = status;
    if (status === 'open') this.lastClose = null;
    // A failed reconnection (1006, no reason) keeps the reason the server gave.
    else if (close && (close.reason || !this.lastClose)) this.lastClose = close;
    this.handlers.onStatus?.(status, this.lastClose);
  }

  /** @param {string} text */
  takeText(text) {
    /** @type {import('./protocol.js').Hello | import('./protocol.js').RunMessage} */
    let msg;
    try {
      msg = JSON.parse(text);
    } catch (e) {
      console.error('bad message from server', e);
      return;
    }
    if (msg.type === 'hello') this.handlers.onHello(msg);
    else this.handlers.onMessage(msg, text);
  }

  /** The socket on the page's own thread, where workers are not available. */
  open() {
    this.setStatus('connecting');
    const ws = new WebSocket(this.url);
    ws.binaryType = 'arraybuffer';
    this.ws = ws;
    ws.onopen = () => {
      this.retryMs = 500;
      this.setStatus('open');
    };
    ws.onmessage = (ev) => {
      if (typeof ev.data === 'string') {
        this.takeText(ev.data);
      } else {
        let chunk;
        try {
          chunk = decodeChunkFrame(ev.data);
        } catch (e) {
          console.error('bad chunk frame', e);
          return;
        }
        this.handlers.onChunk(chunk);
      }
    };
    ws.onclose = (ev) => {
      if (this.ws !== ws) return;
      this.setStatus('closed', { code: ev.code, reason: ev.reason });
      setTimeout(() => this.open(), this.retryMs);
      this.retryMs = Math.min(this.retryMs * 2, 8000);
    };
  }

  get ready() {
    if (this.worker) return this.status === 'open';
    return this.ws?.readyState === WebSocket.OPEN;
  }

  /**
   * @param {object} msg a message of the page (`run`, `cancel`)
   * @returns {boolean} whether it was sent
   */
  send(msg) {
    if (!this.ready) return false;
    const text = JSON.stringify(msg);
    if (this.worker) this.worker.postMessage({ type: 'send', text });
    else this.ws?.send(text);
    return true;
  }
}

/**
 * The /ws URL next to the page, whatever path the page is served under.
 * @param {{protocol: string, host: string, pathname: string}} location
 */
export function socketUrl(location) {
  const proto = location.protocol === 'https:' ? 'wss:' : 'ws:';
  const base = location.pathname.replace(/[^/]*$/, '');
  return `${proto}//${location.host}${base}ws`;
}

/**
 * Why a socket closed, in the page's words: the server's reason when it gave one (see the close
 * codes in docs/protocol.md), else what the code means.
 * @param {Close | null} close
 * @returns {string}
 */
export function closeText(close) {
  if (!close) return 'connection lost';
  if (close.reason) return close.reason;
  if (close.code === 1000) return 'closed';
  if (close.code === 1001) return 'the server went away';
  if (close.code === 1006 || !close.code) return 'connection lost';
  return `closed with code ${close.code}`;
}
