// SPDX-License-Identifier: BSD-3-Clause
// Injected into a test copy of a closed-loop report page by closed_loop_browser_test.sh, after
// the page's own script: moves the time slider by input events, switches the run, plays and
// pauses, and checks what is drawn against the page's data (executed path so far, the plan of
// the latest replan, the latency histogram, the timelines). Writes "PASS: ..." / "FAIL: ..."
// lines into <pre id="flinq-test-results"> and sets data-test-done on <body> at the end.
(function () {
  'use strict';
  var out = [];
  function check(ok, what) { out.push((ok ? 'PASS: ' : 'FAIL: ') + what); }
  var DATA = JSON.parse(document.getElementById('flinq-data').textContent);

  function input(slider, k) {
    slider.value = k;
    slider.dispatchEvent(new Event('input', {bubbles: true}));
  }
  function vertices(path) {
    var d = path.getAttribute('d') || '', pts = [], re = /[ML]\s*(-?[\d.]+)\s+(-?[\d.]+)/g, m;
    while ((m = re.exec(d))) pts.push([Number(m[1]), Number(m[2])]);
    return pts;
  }
  // pairs [{x, y, px, py}] against px = a + s x, py = b − s y with one s > 0 (equal axes).
  function fit(pairs) {
    var N = pairs.length, mx = 0, my = 0, mpx = 0, mpy = 0, num = 0, den = 0, worst = 0;
    pairs.forEach(function (s) { mx += s.x / N; my += s.y / N; mpx += s.px / N; mpy += s.py / N; });
    pairs.forEach(function (s) {
      num += (s.px - mpx) * (s.x - mx) - (s.py - mpy) * (s.y - my);
      den += (s.x - mx) * (s.x - mx) + (s.y - my) * (s.y - my);
    });
    var scale = num / den, a = mpx - scale * mx, b = mpy + scale * my;
    pairs.forEach(function (s) {
      worst = Math.max(worst, Math.abs(a + scale * s.x - s.px), Math.abs(b - scale * s.y - s.py));
    });
    return {n: N, scale: scale, worst: worst};
  }
  function latest(replans, k) {
    var found = -1;
    replans.forEach(function (r, n) { if (r.step <= k) found = n; });
    return found;
  }

  DATA.loops.forEach(function (loop, i) {
    var section = document.querySelectorAll('section.game.closed-loop')[i];
    var name = 'closed loop ' + loop.id;
    var slider = section.querySelector('.time-slider');
    var select = section.querySelector('.run-select');

    // Every step tried: the executed path so far and the latest plan, on one scale.
    function checkRun(n, steps) {
      var run = loop.runs[n], pairs = [], wrong = [];
      steps.forEach(function (k) {
        input(slider, k);
        var r = latest(run.replans, k), plan = r >= 0 ? run.replans[r].plan : null;
        section.querySelectorAll('path.executed').forEach(function (path) {
          var p = Number(path.getAttribute('data-player')), v = vertices(path);
          if (v.length !== k + 1) wrong.push('executed ' + p + ' at ' + k + ': ' + v.length);
          v.forEach(function (px, j) {
            pairs.push({x: run.positions[p][j][0], y: run.positions[p][j][1], px: px[0], py: px[1]});
          });
        });
        section.querySelectorAll('path.planned').forEach(function (path) {
          var p = Number(path.getAttribute('data-player')), v = vertices(path);
          if (Number(path.getAttribute('data-replan')) !== r) wrong.push('plan of ' + k);
          if (v.length !== (plan ? plan[p].length : 0)) wrong.push('plan ' + p + ' at ' + k);
          v.forEach(function (px, j) {
            pairs.push({x: plan[p][j][0], y: plan[p][j][1], px: px[0], py: px[1]});
          });
        });
        var label = section.querySelector('.time-label').textContent;
        if (Math.abs(parseFloat(label.replace('t = ', '')) - k * loop.dt) > 0.051) {
          wrong.push('label ' + label + ' at ' + k);
        }
        var info = section.querySelector('.replan-info').textContent;
        if (r >= 0 && info.indexOf('Replan ' + r + ' at') !== 0) wrong.push('info ' + info);
        var t = run.replans[0].t + k * loop.dt;
        section.querySelectorAll('.timeline line.cursor').forEach(function (c) {
          if (Math.abs(Number(c.getAttribute('data-x')) - t) > 1e-9) wrong.push('cursor at ' + k);
        });
      });
      var f = fit(pairs);
      check(!wrong.length, name + ' run ' + n + ': at steps ' + steps.join(', ') +
            ' the executed path has k + 1 points, the plan is the latest replan\'s, label, ' +
            'info and cursors follow' + (wrong.length ? ' — ' + wrong.slice(0, 4).join('; ') : ''));
      check(f.scale > 0 && f.worst < 0.2, name + ' run ' + n + ': ' + f.n + ' drawn points are ' +
            'the data\'s positions on one scale (worst ' + f.worst.toFixed(3) + ' px)');
    }
    var K = loop.steps, planned = loop.runs[0].replans.filter(function (r) { return r.plan; });
    check(planned.length === loop.runs[0].replans.length && planned.length > 1,
          name + ': run 0 recorded all its ' + planned.length + ' plans');
    checkRun(0, [0, 1, Math.floor(K / 3) + 2, K]);

    // The histogram counts every replan after the first, of all runs, against the budget.
    var finite = loop.latencies.filter(function (v) { return v !== null; });
    var counted = 0, overWrong = 0;
    section.querySelectorAll('svg.latency-histogram rect.bar').forEach(function (b) {
      counted += Number(b.getAttribute('data-count'));
    });
    check(counted === finite.length && finite.length > 0,
          name + ': the histogram counts ' + counted + ' of ' + finite.length + ' latencies');
    var budget = section.querySelector('svg.latency-histogram line.budget');
    check(!!budget === (loop.budget_ms !== null), name + ': a budget line exactly with a budget');
    var overs = finite.filter(function (v) { return v > loop.budget_ms; }).length;
    section.querySelectorAll('svg.latency-histogram rect.bar.over').forEach(function (b) {
      if (Number(b.getAttribute('x')) + Number(b.getAttribute('width')) <
          Number(budget.getAttribute('x1'))) ++overWrong;
    });
    check(overWrong === 0 && (overs === 0 ||
          section.querySelectorAll('svg.latency-histogram rect.bar.over').length > 0),
          name + ': bars past the budget are marked (' + overs + ' latencies over it)');

    // The timelines: one point per replan of the run, one colour per status.
    var replans = loop.runs[0].replans;
    ['latency', 'iterations'].forEach(function (what) {
      var points = section.querySelectorAll('svg.timeline-' + what + ' circle.replan');
      var colours = {}, clash = false;
      points.forEach(function (c) {
        var s = c.getAttribute('data-status'), f = c.getAttribute('fill');
        if (colours[s] && colours[s] !== f) clash = true;
        colours[s] = f;
        if (s !== replans[Number(c.getAttribute('data-replan'))].status) clash = true;
      });
      var fills = Object.keys(colours).map(function (s) { return colours[s]; });
      check(points.length === replans.length && !clash &&
                fills.length === new Set(fills).size,
            name + ': the ' + what + ' timeline has ' + points.length + ' points, coloured by ' +
            Object.keys(colours).join(', '));
    });

    // Another run: its own path; its plans were not recorded, and the page says so.
    if (loop.runs.length > 1) {
      select.value = 1;
      select.dispatchEvent(new Event('change', {bubbles: true}));
      checkRun(1, [0, Math.floor(K / 2), K]);
      check(section.querySelector('.replan-info').textContent.indexOf('not recorded') >= 0,
            name + ': run 1 says its plans were not recorded');
      select.value = 0;
      select.dispatchEvent(new Event('change', {bubbles: true}));
    }
  });

  var section = document.querySelector('section.game.closed-loop');
  var slider = section.querySelector('.time-slider');
  input(slider, 0);
  section.querySelector('.play').dispatchEvent(new MouseEvent('click', {bubbles: true}));
  setTimeout(function () {
    var moved = Number(slider.value);
    check(moved > 0, 'play: the slider advanced to step ' + moved);
    section.querySelector('.play').dispatchEvent(new MouseEvent('click', {bubbles: true}));
    var stopped = Number(slider.value);
    setTimeout(function () {
      check(Number(slider.value) === stopped, 'pause: the slider stays at step ' + stopped);
      var pre = document.createElement('pre');
      pre.id = 'flinq-test-results';
      pre.textContent = '\n' + out.join('\n') + '\n';
      document.body.appendChild(pre);
      document.body.setAttribute('data-test-done', '1');
    }, 1000);
  }, 1000);
})();
