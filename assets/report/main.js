// Draws every section, then applies the link hooks: report.html#t=5 sets every section to
// step 5; #run=baseline:3 overlays that run of each sweep.
try {
  var sweepSections = document.querySelectorAll('section.game:not(.solve):not(.closed-loop)');
  DATA.games.forEach(function (game, i) { setupSweep(i, game, sweepSections[i]); });
  var solveSections = document.querySelectorAll('section.game.solve');
  DATA.solves.forEach(function (group, i) { setupSolve(i, group, solveSections[i]); });
  var loopSections = document.querySelectorAll('section.game.closed-loop');
  DATA.loops.forEach(function (loop, i) { setupClosedLoop(i, loop, loopSections[i]); });
  var hash = window.location.hash || '';
  var t = /(?:^#|&)t=(\d+)/.exec(hash);
  var run = /(?:^#|&)run=([^:&]+):(\d+)/.exec(hash);
  sweepStates.concat(solveStates, loopStates).forEach(function (st, i) {
    if (!st) return;
    if (run && st.game) selectRun(st.index, decodeURIComponent(run[1]), Number(run[2]));
    if (t) setStep(st, Number(t[1]));
  });
  document.body.setAttribute('data-flinq-ready', '1');
} catch (e) {
  showError(e);
  throw e;
}
