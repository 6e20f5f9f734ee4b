// Small helpers over uPlot (from npm at build time) for the portal's charts.
import uPlot from '/assets/vendor/uPlot.esm.js';

const palette = ['#0b5cad', '#1d7f4e', '#8a3fbf', '#b3541e', '#a3192b'];

/// A line chart in `el`: x values and named y series ({label, values, scale?}).
export function lineChart(el, x, series, { xTime = false, yLabel = '', points = false } = {}) {
  if (!el) return null;
  const width = Math.max(300, el.clientWidth || 800);
  const opts = {
    width, height: 230,
    scales: { x: { time: xTime } },
    legend: { live: false },  // names only: '--' beside each until hovered read as missing data
    axes: [{ }, { label: yLabel, size: 60 }],
    series: [{}, ...series.map((s, i) => ({
      label: s.label, stroke: palette[i % palette.length], width: 2, spanGaps: true,
      points: { show: points, size: 6 }, scale: s.scale || 'y',
    }))],
  };
  if (series.some((s) => s.scale === 'y2')) {
    opts.axes.push({ side: 1, scale: 'y2', label: series.find((s) => s.scale === 'y2').axisLabel || '', grid: { show: false }, size: 60 });
  }
  const chart = new uPlot(opts, [x, ...series.map((s) => s.values)], el);
  window.addEventListener('resize', () => chart.setSize({ width: Math.max(300, el.clientWidth), height: 230 }));
  return chart;
}

export function readData(id) {
  const el = document.getElementById(id);
  return el ? JSON.parse(el.textContent) : null;
}
