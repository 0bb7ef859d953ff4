// @ts-check
// The websocket, read in a worker so that the page's drawing never delays it.
//
// On the page's thread every websocket message is a task of its own, queued behind each
// animation frame: while nine growing plots redraw, a run the server computes in 40 ms
// arrives over several hundred. Here the frames are read as fast as the server sends them,
// chunk frames are decoded, and everything is handed to the page in order, in batches: a
// new batch only once the page has taken the previous one, so a busy page gets one message
// per free moment instead of one per frame.
//
// Page → worker: {type: 'open', url} · {type: 'send', text} · {type: 'ack'}
// Worker → page: {type: 'batch', items}, items in arrival order, each one of
//   {kind: 'status', status, close?} · {kind: 'text', text} · {kind: 'chunk', chunk} ·
//   {kind: 'bad-chunk', message}; `close` ({code, reason}) comes with status 'closed'.

import { decodeChunkFrame } from './chunk-frame.js';

/**
 * @typedef {{kind: 'status', status: import('./connection.js').Status, close?: import('./connection.js').Close}
 *   | {kind: 'text', text: string}
 *   | {kind: 'chunk', chunk: import('./chunk-frame.js').Chunk}
 *   | {kind: 'bad-chunk', message: string}} Item
 */
/** @typedef {{type: 'open', url: string} | {type: 'send', text: string} | {type: 'ack'}} Command */

/**
 * The worker's global scope (the page's DOM types describe the page, not a worker).
 * @type {{onmessage: ((ev: MessageEvent<Command>) => void) | null, postMessage: (msg: unknown, transfer: Transferable[]) => void}}
 */
const scope = /** @type {any} */ (self);

/** @type {string | null} */
let url = null;
/** @type {WebSocket | null} */
let ws = null;
let retryMs = 500;
/** @type {Item[]} */
let queue = [];
/** @type {Transferable[]} */
let transfer = [];
let pageHasBatch = false;

scope.onmessage = (ev) => {
  const m = ev.data;
  if (m.type === 'open') {
    url = m.url;
    open();
  } else if (m.type === 'send') {
    if (ws?.readyState === WebSocket.OPEN) ws.send(m.text);
  } else if (m.type === 'ack') {
    pageHasBatch = false;
    flush();
  }
};

function open() {
  if (url === null) return;
  push({ kind: 'status', status: 'connecting' });
  const socket = new WebSocket(url);
  socket.binaryType = 'arraybuffer';
  ws = socket;
  socket.onopen = () => {
    retryMs = 500;
    push({ kind: 'status', status: 'open' });
  };
  socket.onmessage = (ev) => {
    if (typeof ev.data === 'string') {
      push({ kind: 'text', text: ev.data });
      return;
    }
    let chunk;
    try {
      chunk = decodeChunkFrame(ev.data);
    } catch (e) {
      push({ kind: 'bad-chunk', message: String(e instanceof Error ? e.message : e) });
      return;
    }
    for (const c of chunk.columns) transfer.push(c.buffer);
    push({ kind: 'chunk', chunk });
  };
  socket.onclose = (ev) => {
    if (ws !== socket) return;
    push({ kind: 'status', status: 'closed', close: { code: ev.code, reason: ev.reason } });
    setTimeout(open, retryMs);
    retryMs = Math.min(retryMs * 2, 8000);
  };
}

/** @param {Item} item */
function push(item) {
  queue.push(item);
  flush();
}

function flush() {
  if (pageHasBatch || queue.length === 0) return;
  pageHasBatch = true;
  const items = queue;
  const buffers = transfer;
  queue = [];
  transfer = [];
  scope.postMessage({ type: 'batch', items }, buffers);
}
