// @ts-check
// The dashboard: settings ↔ URL ↔ runs on the server ↔ plots, table and schematic.
//
// Everything the page shows about the model comes from the server's hello message: the run
// spec's fields (controls, labels, units, ranges, choices), the signals and how they group
// into panels, the indices. The settings are a map from RunSpec field name to value; the URL
// always holds the share link of what is shown (version, the fields that differ from the
// defaults, and the pinned run A, see share-link.js). A committed change pushes a history
// entry, so back/forward walk through earlier settings and re-run them.

// The page is wired here from modules of one concern each, imported one way (a module imports
// only those above it in this list): page-parts.js (elements, view, schema), run-log.js,
// url-sync.js (the share link into the URL), settings-view.js, page-status.js, pinning.js (A/B),
// run-flow.js (runs over the websocket), redraw-loop.js, settings-input.js, navigation.js (a
// link into the page), test-hook.js (`window.__hddas`), page-build.js.

import { Connection, socketUrl } from './connection.js';
import { SpecSchema } from './run-spec.js';
import { linkQuery } from './share-link.js';
import { state } from './state.js';
import { setDisplayUnits } from './units.js';
import { buildTeaching } from './teaching.js';
import { parts, schema } from './page-parts.js';
import { commitUrl, pinnedValues } from './url-sync.js';
import { showConnection } from './page-status.js';
import { onChunk, onMessage, startRuns } from './run-flow.js';
import { followHistory, loadFromLocation, openPageLink } from './navigation.js';
import { hook, installHook } from './test-hook.js';
import { buildPage } from './page-build.js';

/** @typedef {import('./protocol.js').Hello} Hello */

installHook();

function start() {
  state.conn = new Connection(socketUrl(location), { onHello, onMessage, onChunk, onStatus: showConnection });
  window.addEventListener('popstate', followHistory);
}

/** @param {Hello} msg */
function onHello(msg) {
  if (state.view) {
    // A reconnect: the server is the same program, so keep the page and re-run.
    startRuns();
    parts.contactMap?.retry();
    return;
  }
  state.hello = msg;
  // The display units (mm for metres) of every signal, index and outcome member, as the
  // server's signal table defines them: every panel, table and export reads them (units.js).
  setDisplayUnits(msg);
  state.schema = new SpecSchema(msg.schema);
  state.view = buildPage(msg, state.schema);
  parts.teaching = buildTeaching(hook, state.view, state.schema, {
    open: openPageLink,
    rewriteUrl: () => commitUrl(false),
    linkQuery: () => linkQuery(schema(), state.values, pinnedValues()),
  });
  loadFromLocation();
  state.counters.ready = true;
  startRuns();
}

start();
