// SPDX-License-Identifier: BSD-3-Clause
// Injected into a test copy of a report page by report_browser_test.sh, after the page's own
// script: drives the page through DOM events on its controls (input on the time slider,
// click on play, pause, scatter points and "clear run"), and checks what is drawn against the
// page's data at that step. Writes "PASS: ..." / "FAIL: ..." lines into
// <pre id="flinq-test-results"> and sets data-test-done on <body> when finished.
(function () {
  'use strict';
  var out = [];
  function check(ok, what) { out.push((ok ? 'PASS: ' : 'FAIL: ') + what); }
  var DATA = JSON.parse(document.getElementById('flinq-data').textContent);

  function input(slider, k) {
    slider.value = k;
    slider.dispatchEvent(new Event('input', {bubbles: true}));
  }
  function click(node) {
    node.dispatchEvent(new MouseEvent('click', {bubbles: true, cancelable: true, view: window}));
  }

  // The markers of a section against tracks[n][p][k] (data positions): px = a + s x and
  // py = b - s y with one s > 0 for all (equal axis scaling). Returns the fit.
  function fitMarkers(section, tracks, steps, slider) {
    var samples = [];
    steps.forEach(function (k) {
      input(slider, k);
      section.querySelectorAll('svg.topdown circle.marker').forEach(function (c) {
        var n = Number(c.getAttribute('data-track')), p = Number(c.getAttribute('data-player'));
        var path = tracks[n][p], pos = path[Math.min(k, path.length - 1)];
        if (!pos || c.getAttribute('visibility') === 'hidden') return;
        samples.push({x: pos[0], y: pos[1], px: Number(c.getAttribute('cx')),
                      py: Number(c.getAttribute('cy')), k: k});
      });
    });
    var N = samples.length, mx = 0, my = 0, mpx = 0, mpy = 0;
    samples.forEach(function (s) { mx += s.x / N; my += s.y / N; mpx += s.px / N; mpy += s.py / N; });
    var num = 0, den = 0;
    samples.forEach(function (s) {
      num += (s.px - mpx) * (s.x - mx) - (s.py - mpy) * (s.y - my);
      den += (s.x - mx) * (s.x - mx) + (s.y - my) * (s.y - my);
    });
    var scale = den > 0 ? num / den : NaN, a = mpx - scale * mx, b = mpy + scale * my;
    var worst = 0;
    samples.forEach(function (s) {
      worst = Math.max(worst, Math.abs(a + scale * s.x - s.px), Math.abs(b - scale * s.y - s.py));
    });
    return {n: N, scale: scale, worst: worst, X: function (x) { return a + scale * x; },
            Y: function (y) { return b - scale * y; }};
  }

  function checkSection(section, tracks, horizon, dt, name) {
    var slider = section.querySelector('.time-slider');
    var steps = [0, Math.floor(horizon / 3), Math.floor(2 * horizon / 3), horizon];
    var fit = fitMarkers(section, tracks, steps, slider);
    var markers = section.querySelectorAll('svg.topdown circle.marker').length;
    check(fit.n >= markers * 2 && fit.scale > 0 && fit.worst < 0.6,
          name + ': markers at steps ' + steps.join(', ') + ' are the data\'s positions (' +
          fit.n + ' markers, scale ' + fit.scale.toFixed(3) + ' px/m, worst error ' +
          fit.worst.toFixed(3) + ' px)');
    var k = steps[2];
    input(slider, k);
    var label = section.querySelector('.time-label').textContent;
    check(Math.abs(parseFloat(label.replace('t = ', '')) - k * dt) < 0.051,
          name + ': the time label reads ' + label + ' at step ' + k);
    var cursors = section.querySelectorAll('line.cursor'), wrong = 0;
    cursors.forEach(function (c) {
      if (Math.abs(Number(c.getAttribute('data-x')) - k * dt) > 1e-9) ++wrong;
    });
    if (cursors.length) {
      check(wrong === 0, name + ': ' + cursors.length + ' plot cursors at t = ' + (k * dt).toFixed(3));
    }
    return fit;
  }

  DATA.solves.forEach(function (group, i) {
    var section = document.querySelectorAll('section.game.solve')[i];
    var name = 'solve section ' + group.id;
    var tracks = group.results.map(function (r) { return r.positions; });
    checkSection(section, tracks, group.horizon, group.dt, name);
    var lines = section.querySelectorAll('svg.speed path.line').length;
    var expected = 0;
    group.results.forEach(function (r) { r.speeds.forEach(function (v) { if (v) ++expected; }); });
    check(lines === expected, name + ': ' + lines + ' speed lines, one per player and result');
    var pairs = group.players.length * (group.players.length - 1) / 2;
    check(section.querySelectorAll('svg.distance path.line').length === pairs * group.results.length,
          name + ': a distance line per pair of players and result');
    check(section.querySelectorAll('.inputs svg.input').length > 0, name + ': input plots');
    check(section.querySelectorAll('svg.topdown .lanes path').length === group.polylines.length,
          name + ': ' + group.polylines.length + ' lanes drawn');
    var withLog = group.results.filter(function (r) { return r.log.iteration.length; });
    if (withLog.length) {
      check(section.querySelectorAll('.convergence svg.convergence-costs path.line').length ===
                withLog.length * group.players.length,
            name + ': a cost line per player and logged result');
      var stationary = withLog.some(function (r) { return r.log.stationarity; });
      check(!!section.querySelector('svg.convergence-stationarity') === stationary,
            name + ': a stationarity plot exactly when a log has it');
    }
  });

  DATA.games.forEach(function (game, i) {
    if (!game.solvers) return;
    var section = document.querySelectorAll('section.game:not(.solve)')[i];
    var name = 'sweep section ' + game.id;
    var tracks = game.solvers.map(function (s) { return s.reference.paths; });
    var fit = checkSection(section, tracks, game.horizon, game.dt, name);
    // Click a run with a stored trajectory: its squares sit on that trajectory.
    game.solvers.forEach(function (solver, n) {
      if (!solver.trajectories || !solver.trajectories.runs.length) return;
      var run = solver.trajectories.runs[0], stride = solver.trajectories.stride;
      var points = section.querySelectorAll('svg.scatter')[n].querySelectorAll('.point');
      var target = null;
      points.forEach(function (pt) {
        if (pt.querySelector('title').textContent.indexOf('run ' + run.index + ':') === 0) {
          target = pt;
        }
      });
      check(!!target, name + ': a scatter point for ' + solver.name + ' run ' + run.index);
      if (!target) return;
      click(target);
      var k = stride * Math.min(2, run.positions.length - 1);
      input(section.querySelector('.time-slider'), k);
      var squares = section.querySelectorAll('rect.run-marker'), worst = 0;
      squares.forEach(function (sq, p) {
        var pos = run.positions[k / stride][p];
        worst = Math.max(worst, Math.abs(Number(sq.getAttribute('x')) + 5 - fit.X(pos[0])),
                         Math.abs(Number(sq.getAttribute('y')) + 5 - fit.Y(pos[1])));
      });
      check(squares.length === game.players.length && worst < 0.6,
            name + ': clicking ' + solver.name + ' run ' + run.index + ' draws its ' +
            squares.length + ' positions at step ' + k + ' (worst error ' + worst.toFixed(3) +
            ' px)');
      check(section.querySelector('.run-info').textContent.indexOf(
                solver.name + ' run ' + run.index + ':') === 0,
            name + ': the run is described');
      // Its convergence beside the references', when the sweep stored its log.
      var logged = game.solvers.filter(function (s) { return s.reference.log.iteration.length; });
      var costLines = section.querySelectorAll('svg.convergence-costs path.line').length;
      check(costLines === (logged.length + (run.log ? 1 : 0)) * game.players.length,
            name + ': ' + costLines + ' cost lines with ' + solver.name + ' run ' + run.index +
            (run.log ? ' (logged)' : ' (no log)') + ' selected');
      click(section.querySelector('.clear-run'));
      check(section.querySelectorAll('rect.run-marker').length === 0 &&
                section.querySelectorAll('svg.convergence-costs path.line').length ===
                    logged.length * game.players.length,
            name + ': "clear run" removes it and its convergence');
    });
  });

  // Play advances the first section with controls; pause stops it.
  var section = document.querySelector('section.game .play') &&
                document.querySelector('section.game .play').closest('section');
  var slider = section.querySelector('.time-slider');
  input(slider, 0);
  click(section.querySelector('.play'));
  check(section.querySelector('.play').textContent.indexOf('pause') >= 0,
        'play: the button turns into pause');
  setTimeout(function () {
    var moved = Number(slider.value);
    check(moved > 0, 'play: the slider advanced to step ' + moved);
    click(section.querySelector('.play'));
    var stopped = Number(slider.value);
    setTimeout(function () {
      check(Number(slider.value) === stopped, 'pause: the slider stays at step ' + stopped);
      var pre = document.createElement('pre');
      pre.id = 'flinq-test-results';
      pre.textContent = '\n' + out.join('\n') + '\n';
      document.body.appendChild(pre);
      document.body.setAttribute('data-test-done', '1');
    }, 1500);
  }, 1500);
})();
