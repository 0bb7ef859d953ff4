// Rerun export (rerun.io): a "Download .rrd" link for the current run, or for the pinned
// A/B pair, and a "Send to Rerun" button that asks the server to stream the same recording to
// the viewer it was started with. Both stay hidden unless the server's hello says it can
// (`hello.rerun = {rrd, send}`): a server built without Rerun support has neither endpoint.

/**
 * Query of the recording endpoints. With a pinned run, A is the pinned run and B the current
 * one, passed whole as `vs=<percent-encoded query>` so its own `&` and `=` survive.
 * @param {string} query share query of the current run
 * @param {string|null} pinnedQuery share query of the pinned run A, or null
 */
export function recordingQuery(query, pinnedQuery) {
  if (pinnedQuery === null || pinnedQuery === undefined) return query;
  const vs = `vs=${encodeURIComponent(query)}`;
  return pinnedQuery ? `${pinnedQuery}&${vs}` : vs;
}

export class RerunButtons {
  /**
   * @param {{rrd?: boolean, send?: boolean}|undefined} capabilities `hello.rerun`
   * @param {(id: string) => HTMLElement} byId
   */
  constructor(capabilities, byId) {
    this.link = byId('rrd-link');
    this.send = byId('rerun-send');
    this.feedback = byId('rerun-feedback');
    this.query = '';
    this.link.hidden = !capabilities?.rrd;
    this.send.hidden = !capabilities?.send;
    this.send.addEventListener('click', () => this.sendToViewer());
  }

  /** Points both buttons at the current run (and the pinned run A, if any). */
  update(query, pinnedQuery) {
    this.query = recordingQuery(query, pinnedQuery);
    this.link.href = `api/run.rrd${this.query ? '?' + this.query : ''}`;
    this.link.textContent = pinnedQuery === null || pinnedQuery === undefined ? 'Download .rrd' : 'Download A/B .rrd';
  }

  async sendToViewer() {
    this.send.disabled = true;
    this.feedback.textContent = 'Running and sending to Rerun…';
    try {
      const res = await fetch(`api/rerun/send${this.query ? '?' + this.query : ''}`, { method: 'POST' });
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
