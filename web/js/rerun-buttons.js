// @ts-check
// Rerun export (rerun.io): a "Download .rrd" link for the current run, or for the pinned
// A/B pair, and a "Send to Rerun" button that asks the server to stream the same recording to
// the viewer it was started with. Both stay hidden unless the server's hello says it can
// (`hello.rerun = {rrd, send}`): a server built without Rerun support has neither endpoint.

import { setAttr, setText } from './dom-write.js';

/**
 * Query of the recording endpoints: the version first, then the run's pairs. With a pinned
 * run, A is the pinned run and B the current one, passed whole as `vs=<percent-encoded query>`
 * so its own `&` and `=` survive. The server reads each of the two as a share link of its
 * own, so B's query carries the version too (a `vs` without one would be read as version 1).
 * @param {number} version run-spec version of both runs' pairs
 * @param {string} pairs share pairs of the current run (no version)
 * @param {string | null} pinnedPairs share pairs of the pinned run A, or null
 */
export function recordingQuery(version, pairs, pinnedPairs) {
  /** @param {string} p */
  const withVersion = (p) => `v=${version}${p ? '&' + p : ''}`;
  if (pinnedPairs === null) return withVersion(pairs);
  return `${withVersion(pinnedPairs)}&vs=${encodeURIComponent(withVersion(pairs))}`;
}

export class RerunButtons {
  /**
   * @param {import('./protocol.js').RerunCapabilities | undefined} capabilities `hello.rerun`
   * @param {{link: HTMLAnchorElement, send: HTMLButtonElement, feedback: HTMLElement}} elements
   */
  constructor(capabilities, elements) {
    this.link = elements.link;
    this.send = elements.send;
    this.feedback = elements.feedback;
    this.query = '';
    this.link.hidden = !capabilities?.rrd;
    this.send.hidden = !capabilities?.send;
    this.send.addEventListener('click', () => this.sendToViewer());
  }

  /**
   * Points both buttons at the current run (and the pinned run A, if any).
   * @param {number} version
   * @param {string} pairs
   * @param {string | null} pinnedPairs
   */
  update(version, pairs, pinnedPairs) {
    this.query = recordingQuery(version, pairs, pinnedPairs);
    setAttr(this.link, 'href', `api/run.rrd?${this.query}`);
    setText(this.link, pinnedPairs === null ? 'Download .rrd' : 'Download A/B .rrd');
  }

  async sendToViewer() {
    this.send.disabled = true;
    this.feedback.textContent = 'Running and sending to Rerun…';
    try {
      const res = await fetch(`api/rerun/send?${this.query}`, { method: 'POST' });
      const body = await res.json().catch(() => ({}));
      this.feedback.textContent = res.ok
        ? `Sent to the Rerun viewer at ${body.viewer}.`
        : `Not sent: ${body.error?.message ?? res.statusText}`;
    } catch (e) {
      this.feedback.textContent = `Not sent: ${e}`;
    } finally {
      this.send.disabled = false;
    }
  }
}
