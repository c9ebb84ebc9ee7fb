// The lesson's curves widget: four learning curves recorded from real runs (static/data/curves.json,
// written by bench/lesson_curves.sh), each with the module's reading of its shape — corrected where
// the module is wrong — and the command that reproduces it. Mounted on
// `<div class="widget curves" data-widget="curves">` (src/course/widget.rs).

import { envCatalog } from './api.js';
import { LineChart, PALETTE } from './chart.js';
import { el, fmt } from './ui.js';

const DATA_URL = '/static/data/curves.json';

/** The module's reading of each shape, and what to add to it (or to correct). */
const READINGS = {
  rising: {
    color: '#007f5f',
    verdict: 'Subindo: aprendendo ✓',
    note: 'Leitura certa: o agente está melhorando. Deixe treinar e veja onde a curva vai parar.',
  },
  plateau: {
    color: '#0b5cad',
    verdict: 'Platô: convergiu ✓',
    note: 'Só é “convergiu” se o platô estiver perto do melhor possível (aqui, o máximo do ambiente). Um platô muito abaixo do máximo, ou no nível do agente ao acaso, é um agente travado, não convergido.',
  },
  falling: {
    color: '#b3261e',
    verdict: 'Descendo: problema ✗',
    note: 'A política piorou depois de aprender: atualizações grandes demais a empurraram para longe. O que fazer: reduzir learning_rate (ou usar um schedule linear até 0), menos n_epochs, clip_range menor, target_kl; olhar train/approx_kl e train/clip_fraction; e guardar o melhor checkpoint, não só o último.',
  },
  noisy: {
    color: '#8a6d00',
    verdict: 'Muito ruidoso: o módulo diz “aumentar batch_size”',
    note: 'Correção: o sobe-e-desce de ep_rew_mean vem da diferença entre episódios (cada um começa num ponto diferente e o agente sorteia ações). batch_size é só o tamanho do minibatch de cada passo de gradiente e não torna os episódios parecidos. Para aprender de forma mais suave, colete mais amostras por atualização (n_steps × n_envs maior) ou use um learning_rate menor; para ler a curva, suavize-a e avalie com mais episódios.',
  },
};

const ORDER = ['rising', 'plateau', 'falling', 'noisy'];

let recorded = null;
/** The recorded curves of static/data/curves.json, fetched once per page (the quizzes show them too). */
export function recordedCurves() {
  recorded ??= (async () => {
    const response = await fetch(DATA_URL, { headers: { Accept: 'application/json' } });
    if (!response.ok) throw new Error(`não foi possível ler ${DATA_URL} (${response.status}).`);
    const curves = await response.json();
    if (!Array.isArray(curves) || !curves.length) throw new Error(`${DATA_URL} não tem curvas.`);
    return curves;
  })().catch((error) => {
    recorded = null;
    throw error;
  });
  return recorded;
}

/**
 * Recorded curve `c` as a chart appended to `parent`, with the env's "solved" line when it has one
 * (`info`, its entry of GET /api/envs). `label` names the series.
 */
export function curveChart(parent, c, info, { color = PALETTE[0], label = 'ep_rew_mean' } = {}) {
  const guides = [];
  if (Number.isFinite(info?.reward_threshold)) guides.push({ y: info.reward_threshold, label: `resolvido: ${fmt.num(info.reward_threshold)}` });
  const chart = new LineChart(parent, {
    title: `${c.env}: rollout/ep_rew_mean`,
    xName: 'passo',
    height: 190,
    guides,
    className: 'curve-chart',
  });
  chart.addSeries('curve', { label, color });
  chart.extend(
    'curve',
    c.points.map((p) => p[0]),
    c.points.map((p) => p[1]),
  );
  return chart;
}

export async function mount(root) {
  const curves = [...(await recordedCurves())];
  const envs = await envCatalog().catch(() => []);
  curves.sort((a, b) => ORDER.indexOf(a.kind) - ORDER.indexOf(b.kind));

  const grid = el('div', { class: 'curves-grid' });
  root.replaceChildren(
    el('p', { class: 'ev-intro', text: 'Quatro treinos de verdade, gravados com o Reforço. Cada gráfico é o rollout/ep_rew_mean (a média dos últimos 100 episódios de treino) a cada atualização.' }),
    grid,
  );
  curves.forEach((c, i) => grid.append(card(c, i, envs.find((e) => e.id === c.env))));
  // The recorded runs come with the mount: nothing else to start.
  root.dataset.started = 'true';
}

function card(c, i, info) {
  const reading = READINGS[c.kind] ?? { color: '#444c55', verdict: c.kind, note: '' };
  const titleId = `curve-${i}-title`;
  const box = el('article', { class: `curve-card curve-${c.kind}`, 'aria-labelledby': titleId, dataset: { kind: c.kind } });
  box.append(el('h3', { id: titleId, class: 'curve-title', text: c.title_pt }));
  curveChart(box, c, info, { color: reading.color, label: c.title_pt });
  box.append(
    el('p', { class: 'curve-verdict' }, el('span', { class: 'muted', text: 'Leitura do módulo: ' }), el('strong', { text: reading.verdict })),
    reading.note ? el('p', { class: 'curve-note', text: reading.note }) : null,
    el('p', { class: 'curve-explanation', text: c.explanation_pt }),
    el('p', { class: 'curve-command-label', text: 'Para reproduzir, com a linha de comando do Reforço (README, “Command line”):' }),
    el('pre', { class: 'curve-command' }, el('code', {}, commandParts(c.command))),
  );
  return box;
}

/**
 * The command as text, with each `--flag` kept whole (a narrow card would otherwise break
 * `--timesteps` after its dashes); its text is the command, unchanged, for copying.
 */
function commandParts(command) {
  return command.split(' ').flatMap((word, i) => [i ? ' ' : null, word.startsWith('--') ? el('span', { class: 'nowrap', text: word }) : word]);
}
