// Single-solve sections: the results of one game overlaid on the road with a time slider,
// their speeds, inputs and the players' distances over time, and their convergence.
var solveStates = [];

// distances[pair][k] between the players' positions of one result (null where unknown).
function pairDistances(positions, i, j) {
  var n = Math.min(positions[i].length, positions[j].length), out = [];
  for (var k = 0; k < n; ++k) {
    var a = positions[i][k], b = positions[j][k];
    out.push(a && b ? Math.hypot(a[0] - b[0], a[1] - b[1]) : null);
  }
  return out;
}

function timesOf(values, dt) { return values.map(function (v, k) { return k * dt; }); }

function setupSolve(si, group, section) {
  var styles = trackStyles(group.results.map(function (r) { return r.solver; }));
  var tracks = group.results.map(function (r, n) {
    return {label: r.label, paths: r.positions, dash: styles[n].dash, filled: styles[n].filled,
            status: r.status};
  });
  var road = drawRoad(section.querySelector('svg.topdown'), 'flinq-solve-clip-' + si,
                      {players: group.players, polylines: group.polylines, tracks: tracks});
  var styleLegend = tracks.map(function (t) {
    return {label: t.label, color: '#343a40', dash: t.dash};
  });
  var playerLegend = group.players.map(function (p, i) {
    return {label: p.name, color: playerColor(i)};
  });
  var timed = [];  // plots over time, whose cursor follows the slider

  var speeds = [];
  group.results.forEach(function (r, n) {
    r.speeds.forEach(function (v, p) {
      if (v) speeds.push({label: group.players[p].name + ', ' + r.label, color: playerColor(p),
                          dash: styles[n].dash, xs: timesOf(v, group.dt), values: v});
    });
  });
  timed.push(linePlot(section.querySelector('svg.speed'),
                      {title: 'Speed', xlabel: 't (s)', ylabel: 'v (m/s)', series: speeds,
                       legend: playerLegend.concat(styleLegend), cursor: true, width: 520}));

  var distances = [], pairLegend = [], pair = 0;
  for (var i = 0; i < group.players.length; ++i) {
    for (var j = i + 1; j < group.players.length; ++j, ++pair) {
      var color = PAIR_COLORS[pair % PAIR_COLORS.length];
      var name = group.players[i].name + ' – ' + group.players[j].name;
      pairLegend.push({label: name, color: color});
      group.results.forEach(function (r, n) {
        var d = pairDistances(r.positions, i, j);
        distances.push({label: name + ', ' + r.label, color: color, dash: styles[n].dash,
                        xs: timesOf(d, group.dt), values: d});
      });
    }
  }
  timed.push(linePlot(section.querySelector('svg.distance'),
                      {title: 'Distance between players', xlabel: 't (s)',
                       ylabel: 'distance (m)', series: distances,
                       legend: pairLegend.concat(styleLegend), cursor: true, width: 520}));

  // One plot per input name (players of one model share their inputs' names).
  var names = [];
  group.results.forEach(function (r) {
    r.inputs.forEach(function (input) {
      input.names.forEach(function (nm) { if (names.indexOf(nm) < 0) names.push(nm); });
    });
  });
  var inputs = section.querySelector('.inputs');
  names.forEach(function (nm) {
    var series = [];
    group.results.forEach(function (r, n) {
      r.inputs.forEach(function (input, p) {
        var c = input.names.indexOf(nm);
        if (c < 0) return;
        series.push({label: group.players[p].name + ', ' + r.label, color: playerColor(p),
                     dash: styles[n].dash, xs: timesOf(input.values[c], group.dt),
                     values: input.values[c]});
      });
    });
    var svg = plotSvg(inputs, 'input');
    svg.setAttribute('data-input', nm);
    timed.push(linePlot(svg, {title: 'Input ' + nm, xlabel: 't (s)', ylabel: nm,
                              series: series, legend: playerLegend.concat(styleLegend),
                              cursor: true}));
  });
  if (!names.length) inputs.textContent = 'The results name no inputs.';

  drawConvergence(section.querySelector('.convergence'), group.players,
                  group.results.map(function (r, n) {
                    return {label: r.label, dash: styles[n].dash, color: solverColor(r.solver),
                            log: r.log};
                  }));

  var st = {index: si, road: road, horizon: group.horizon, dt: group.dt};
  st.onStep = function (k) {
    placeRoad(road, k);
    timed.forEach(function (plot) { plot.setCursor(k * group.dt); });
  };
  solveStates[si] = st;
  wirePlayback(st, section);
}
