// The lesson's compare widget (the mini-project): policies — the random one, the env's classic
// controllers and, with "trained", one of the student's jobs — evaluated on the server on the same
// seeds, in one table, with the first episodes of each drawn side by side. Mounted on
// `<div class="widget compare" data-env data-policies data-n-eval-episodes data-seed>`
// (src/course/widget.rs).

import { api, envCatalog, widgetId } from './api.js';
import { episodePlayer, reloadJobOptions, MAX_TRAJECTORIES, meanStd, trajectoryComparison } from './evaluation-view.js';
import { el, errorContent, fmt, policyName } from './ui.js';

/** The API's defaults for POST /api/envs/{env}/compare. */
const DEFAULT_EPISODES = 100;
const DEFAULT_SEED = 1000000;

/** The policies inside a sentence, with their articles. */
const POLICY_PHRASES = {
  random: 'a política ao acaso (random)',
  reactive: 'o controlador reativo (reactive)',
  potential: 'o de campo potencial (potential)',
  proportional: 'o controlador proporcional (proportional)',
  'proportional-reverse': 'o proporcional com ré (proportional-reverse)',
};

/** "a, b e c". */
const listPt = (items) => (items.length < 2 ? items.join('') : `${items.slice(0, -1).join(', ')} e ${items[items.length - 1]}`);

/** How a policy of the request (or of the answer: `job:12`) reads in the page. */
function policyLabel(name) {
  const job = /^job:(\d+)$/.exec(name);
  if (job) return `Sua política treinada (#${job[1]})`;
  const label = policyName(name);
  return label.charAt(0).toUpperCase() + label.slice(1);
}

let mounted = 0;

export async function mount(root) {
  const uid = `cmp${mounted}`;
  mounted += 1;
  const envId = root.dataset.env;
  const envs = await envCatalog();
  const info = envs.find((e) => e.id === envId);
  if (!info) throw new Error(`o ambiente ${envId} não existe neste servidor.`);
  const widget = new CompareWidget(root, info, uid);
  if (widget.wantsTrained) {
    // A job trained higher up the page becomes choosable as soon as it ends.
    window.addEventListener('reforco:job-ended', () => widget.refresh());
    await widget.refresh();
  }
  await widget.restore();
}

class CompareWidget {
  constructor(root, info, uid) {
    this.root = root;
    this.info = info;
    this.uid = uid;
    this.widget = widgetId(root);
    const names = (root.dataset.policies || 'random').split(/\s+/).filter(Boolean);
    this.named = names.filter((p) => p !== 'trained');
    this.wantsTrained = names.includes('trained');
    this.episodes = Number(root.dataset.nEvalEpisodes) || DEFAULT_EPISODES;
    this.seed = root.dataset.seed !== undefined && root.dataset.seed !== '' ? Number(root.dataset.seed) : DEFAULT_SEED;
    this.build();
  }

  build() {
    const n = this.episodes;
    const listed = [...this.named.map((p) => POLICY_PHRASES[p] ?? p), ...(this.wantsTrained ? ['a sua política treinada'] : [])];
    this.compareButton = el('button', { type: 'submit', class: 'primary', dataset: { action: 'compare', start: '' }, text: 'Comparar' });
    const form = el('form', { class: 'ev-form cmp-form', novalidate: true, 'aria-label': `Comparar políticas em ${this.info.id}` });
    if (this.wantsTrained) {
      const selectId = `${this.uid}-job`;
      this.select = el('select', { id: selectId, name: 'job', 'aria-describedby': `${selectId}-help` });
      this.refreshButton = el('button', { type: 'button', dataset: { action: 'refresh' }, text: 'Atualizar a lista', onclick: () => this.refresh() });
      this.picker = el(
        'div',
        { class: 'field ev-field' },
        el('label', { for: selectId, text: 'Política treinada' }),
        this.select,
        el('p', { class: 'field-help', id: `${selectId}-help`, text: `Um treino seu de ${this.info.id}, concluído ou parado.` }),
      );
      this.noJob = el('p', { class: 'empty-state', hidden: true });
      form.append(this.picker, el('div', { class: 'ev-buttons' }, this.compareButton, this.refreshButton));
    } else {
      form.append(el('div', { class: 'ev-buttons' }, this.compareButton));
    }
    form.addEventListener('submit', (e) => {
      e.preventDefault();
      this.compare();
    });
    this.status = el('p', { class: 'status-line cmp-status', role: 'status', 'aria-live': 'polite' });
    this.error = el('p', { class: 'form-error', role: 'alert', hidden: true });
    this.result = el('div', { class: 'cmp-result', hidden: true });
    this.root.replaceChildren(
      el(
        'p',
        { class: 'ev-intro' },
        `Compara ${listPt(listed)} no ${this.info.id}: cada política joga os mesmos ${n} episódios, com as sementes ${fmt.int(this.seed)} a ${fmt.int(this.seed + n - 1)} (a política treinada sem sorteio, deterministic=True).`,
      ),
      form,
      this.noJob ?? null,
      this.status,
      this.error,
      this.result,
    );
  }

  async refresh() {
    this.error.hidden = true;
    this.refreshButton.disabled = true;
    try {
      const jobs = await reloadJobOptions(this.select, this.info.id);
      const none = jobs.length === 0;
      this.select.disabled = none;
      this.picker.hidden = none;
      this.noJob.hidden = !none;
      this.noJob.textContent = none
        ? `Você ainda não tem um treino de ${this.info.id}: a comparação vai sem a política treinada. Treine uma no playground (o preset ajustado aprende mais rápido), espere terminar e aperte “Atualizar a lista”.`
        : '';
      // Without the select the refresh button moves next to the note.
      if (none) this.noJob.append(' ', this.refreshButton);
      else this.compareButton.after(this.refreshButton);
    } catch (error) {
      this.showError(error, 'Não foi possível listar os treinos: ');
    } finally {
      this.refreshButton.disabled = false;
    }
  }

  showError(error, prefix) {
    this.error.replaceChildren(...errorContent(error, prefix));
    this.error.hidden = false;
  }

  /** The student's latest comparison in this widget, as the server kept it. */
  async restore() {
    if (!this.widget) return;
    try {
      const { comparisons } = await api(`/api/comparisons?widget=${encodeURIComponent(this.widget)}&limit=1`);
      if (comparisons.length && this.result.hidden) {
        const c = comparisons[0];
        this.status.textContent = `A sua última comparação aqui (${fmt.date(c.created_ms)}).`;
        // The trained policy it compared is the one the picker shows.
        const trained = c.policies.map((p) => /^job:(\d+)$/.exec(p.policy)?.[1]).find(Boolean);
        if (trained && this.select && [...this.select.options].some((o) => o.value === trained)) this.select.value = trained;
        this.show(c);
      }
    } catch (error) {
      this.showError(error, 'Não foi possível reencontrar a sua comparação: ');
    }
  }

  policies() {
    const out = [...this.named];
    const job = this.select && !this.select.disabled ? Number(this.select.value) : 0;
    if (job) out.push({ job });
    return out;
  }

  async compare() {
    const policies = this.policies();
    const n = this.episodes;
    this.error.hidden = true;
    this.compareButton.disabled = true;
    this.compareButton.textContent = 'Comparando…';
    this.status.textContent = `Jogando ${n} episódios com cada uma das ${policies.length} políticas…`;
    try {
      const body = { policies, n_eval_episodes: n, seed: this.seed, n_trajectories: Math.min(MAX_TRAJECTORIES, n), widget: this.widget ?? undefined };
      const comparison = await api(`/api/envs/${encodeURIComponent(this.info.id)}/compare`, { method: 'POST', body });
      const without = this.wantsTrained && !policies.some((p) => typeof p === 'object');
      this.status.textContent = `Comparação pronta${without ? ', sem a política treinada (você ainda não tem um treino deste ambiente)' : ''}.`;
      this.show(comparison);
      this.root.dataset.started = 'true';
    } catch (error) {
      this.status.textContent = '';
      this.showError(error);
    } finally {
      this.compareButton.disabled = false;
      this.compareButton.textContent = 'Comparar';
    }
  }

  show(c) {
    const n = c.n_eval_episodes;
    const dash = (x, f) => (Number.isFinite(x) ? f(x) : '—');
    const hasSuccess = c.policies.some((p) => Number.isFinite(p.success_rate));
    const rows = c.policies.map((p) =>
      el(
        'tr',
        { dataset: { policy: p.policy } },
        el('th', { scope: 'row', text: policyLabel(p.policy) }),
        el('td', { class: 'num' }, rateCell(p.success_rate, 'good')),
        el('td', { class: 'num' }, rateCell(p.collision_rate, 'bad')),
        el('td', { class: 'num', text: dash(p.mean_time_to_goal, (x) => fmt.num(x, 3)) }),
        el('td', { class: 'num', text: dash(p.mean_path_length, (x) => fmt.num(x, 3)) }),
        el('td', { class: 'num', text: meanStd(p) }),
      ),
    );
    const table = el(
      'div',
      { class: 'table-wrap' },
      el(
        'table',
        { class: 'jobs-table cmp-table' },
        el('caption', { class: 'sr-only', text: `Comparação de políticas em ${c.env}, ${n} episódios` }),
        el(
          'thead',
          {},
          el(
            'tr',
            {},
            el('th', { scope: 'col', text: 'Política' }),
            el('th', { scope: 'col', class: 'num', text: 'Sucesso' }),
            el('th', { scope: 'col', class: 'num', text: 'Colisões' }),
            el('th', { scope: 'col', class: 'num', text: 'Tempo até o objetivo (s)' }),
            el('th', { scope: 'col', class: 'num', text: 'Comprimento do caminho (m)' }),
            el('th', { scope: 'col', class: 'num', text: 'Retorno médio ± desvio' }),
          ),
        ),
        el('tbody', {}, rows),
      ),
    );
    const grid = el('div', { class: 'cmp-plots' });
    const shown = Math.min(n, MAX_TRAJECTORIES);
    this.result.replaceChildren(
      el('p', { class: 'cmp-seeds' }, el('strong', { text: `Mesmas ${fmt.int(n)} sementes (a partir de ${fmt.int(c.seed)}) para todas as políticas` }), `: o episódio k de cada uma começa do mesmo jeito, com a semente ${fmt.int(c.seed)} + k.`),
      table,
      el(
        'p',
        { class: 'field-help cmp-notes' },
        hasSuccess
          ? 'Tempo até o objetivo e comprimento do caminho: médias só dos episódios que chegaram (— quando nenhum chegou). Tempo em segundos de simulação.'
          : 'Este ambiente não tem objetivo a alcançar: compare pelo retorno.',
      ),
      el('h4', { text: `Os primeiros ${shown} episódios de cada política (sementes ${fmt.int(c.seed)} a ${fmt.int(c.seed + shown - 1)})` }),
      grid,
    );
    this.result.hidden = false;
    const columns = c.policies.map((p) => ({ title: policyLabel(p.policy), trajectories: p.result?.trajectories }));
    trajectoryComparison(grid, this.info, columns);
    episodePlayer(grid, this.info, columns);
  }
}

/** A rate as text with a small bar under it (the text is what screen readers get). */
function rateCell(rate, tone) {
  if (!Number.isFinite(rate)) return '—';
  return el(
    'span',
    { class: 'cmp-rate' },
    fmt.pct(rate),
    el('span', { class: `cmp-bar cmp-bar-${tone}`, 'aria-hidden': 'true' }, el('span', { style: `width:${(rate * 100).toFixed(1)}%` })),
  );
}
