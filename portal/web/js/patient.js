// The patient page's progress charts: one point per session.
import { lineChart, readData } from '/assets/js/charts.js';

const points = readData('progress-data') || [];
const x = points.map((p) => p.t);
const col = (k) => points.map((p) => p[k]);
if (points.length > 0) {
  lineChart(document.getElementById('chart-rom'), x, [
    { label: 'elbow range of motion', values: col('rom') },
    { label: 'peak elbow flexion', values: col('peak') },
    { label: 'shoulder elevation range', values: col('shoulder') },
  ], { xTime: true, yLabel: 'degrees', points: true });
  lineChart(document.getElementById('chart-smooth'), x, [
    { label: 'SPARC', values: col('sparc') },
    { label: 'LDLJ', values: col('ldlj'), scale: 'y2', axisLabel: 'LDLJ' },
  ], { xTime: true, yLabel: 'SPARC', points: true });
  lineChart(document.getElementById('chart-quality'), x, [
    { label: 'occluded %', values: col('occluded') },
    { label: 'motion sensor only %', values: col('inertial') },
  ], { xTime: true, yLabel: '% of the session', points: true });
} else {
  for (const id of ['chart-rom', 'chart-smooth', 'chart-quality']) {
    const el = document.getElementById(id);
    if (el) el.textContent = 'No session with figures yet.';
  }
}
document.body.dataset.ready = '1';
