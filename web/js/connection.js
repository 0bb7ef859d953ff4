// The websocket to the server: JSON text messages both ways, binary chunk frames from the
// server, and reconnection with back-off when the socket drops.

import { decodeChunkFrame } from './chunk-frame.js';

export class Connection {
  /**
   * @param {string} url ws:// or wss:// URL of /ws
   * @param {{onHello, onMessage, onChunk, onStatus}} handlers
   *   onMessage(msg, text) gets the parsed message and its text (for exact number texts).
   */
  constructor(url, handlers) {
    this.url = url;
    this.handlers = handlers;
    this.ws = null;
    this.retryMs = 500;
    this.open();
  }

  open() {
    this.handlers.onStatus?.('connecting');
    const ws = new WebSocket(this.url);
    ws.binaryType = 'arraybuffer';
    this.ws = ws;
    ws.onopen = () => {
      this.retryMs = 500;
      this.handlers.onStatus?.('open');
    };
    ws.onmessage = (ev) => {
      if (typeof ev.data === 'string') {
        let msg;
        try {
          msg = JSON.parse(ev.data);
        } catch (e) {
          console.error('bad message from server', e);
          return;
        }
        if (msg.type === 'hello') this.handlers.onHello(msg);
        else this.handlers.onMessage(msg, ev.data);
      } else {
        try {
          this.handlers.onChunk(decodeChunkFrame(ev.data));
        } catch (e) {
          console.error('bad chunk frame', e);
        }
      }
    };
    ws.onclose = () => {
      if (this.ws !== ws) return;
      this.handlers.onStatus?.('closed');
      setTimeout(() => this.open(), this.retryMs);
      this.retryMs = Math.min(this.retryMs * 2, 8000);
    };
  }

  get ready() {
    return this.ws?.readyState === WebSocket.OPEN;
  }

  send(msg) {
    if (!this.ready) return false;
    this.ws.send(JSON.stringify(msg));
    return true;
  }
}

/** The /ws URL next to the page, whatever path the page is served under. */
export function socketUrl(location) {
  const proto = location.protocol === 'https:' ? 'wss:' : 'ws:';
  const base = location.pathname.replace(/[^/]*$/, '');
  return `${proto}//${location.host}${base}ws`;
}
