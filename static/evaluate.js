// The lesson's evaluate widget: one of the student's trained jobs on an env, evaluated on the
// server as SB3's evaluate_policy does (deterministic), beside the random policy on the same
// seeds; the module's verdict, and why its bands do not fit every env; the first episodes of both.
// Mounted on `<div class="widget evaluate" data-env data-n-eval-episodes>` (src/course/widget.rs).

import { api, envCatalog, widgetId } from './api.js';
import { episodePlayer, evaluationFacts, factList, reloadJobOptions, MAX_TRAJECTORIES, trajectoryComparison } from './evaluation-view.js';
import { el, errorContent, fmt } from './ui.js';

/** SB3's evaluate_policy default, and the API's. */
const DEFAULT_EPISODES = 10;
const SEED = 0;

/** The module's verdict: bands of the mean return, whatever the env. */
export function moduleVerdict(mean) {
  if (mean > 80) return 'EXCELENTE ✓';
  if (mean > 50) return 'BOM';
  if (mean > 0) return 'MEDIANO';
  return 'RUIM';
}

let mounted = 0;

export async function mount(root) {
  const uid = `ev${mounted}`;
  mounted += 1;
  const envId = root.dataset.env;
  const envs = await envCatalog();
  const info = envs.find((e) => e.id === envId);
  if (!info) throw new Error(`o ambiente ${envId} não existe neste servidor.`);
  const widget = new EvaluateWidget(root, info, uid);
  // A job trained higher up the page becomes choosable as soon as it ends.
  window.addEventListener('reforco:job-ended', () => widget.refresh());
  await widget.refresh();
  await widget.restore();
}

class EvaluateWidget {
  constructor(root, info, uid) {
    this.root = root;
    this.info = info;
    this.uid = uid;
    this.widget = widgetId(root);
    this.episodes = Number(root.dataset.nEvalEpisodes) || DEFAULT_EPISODES;
    this.build();
  }

  build() {
    const n = this.episodes;
    const selectId = `${this.uid}-job`;
    this.select = el('select', { id: selectId, name: 'job', 'aria-describedby': `${selectId}-help` });
    this.evalButton = el('button', { type: 'submit', class: 'primary', dataset: { action: 'evaluate', start: '' }, text: 'Avaliar' });
    this.refreshButton = el('button', { type: 'button', dataset: { action: 'refresh' }, text: 'Atualizar a lista', onclick: () => this.refresh() });
    this.picker = el(
      'div',
      { class: 'field ev-field' },
      el('label', { for: selectId, text: `Seu treino de ${this.info.id}` }),
      this.select,
      el('p', { class: 'field-help', id: `${selectId}-help`, text: 'Treinos concluídos ou parados, o mais novo primeiro.' }),
    );
    this.empty = el('p', { class: 'empty-state', hidden: true });
    this.status = el('p', { class: 'status-line ev-status', role: 'status', 'aria-live': 'polite' });
    this.error = el('p', { class: 'form-error', role: 'alert', hidden: true });
    this.result = el('div', { class: 'eval-result', hidden: true });
    const form = el(
      'form',
      { class: 'ev-form', novalidate: true, 'aria-label': `Avaliar um treino de ${this.info.id}` },
      this.picker,
      el('div', { class: 'ev-buttons' }, this.evalButton, this.refreshButton),
    );
    form.addEventListener('submit', (e) => {
      e.preventDefault();
      this.evaluate();
    });
    this.root.replaceChildren(
      el(
        'p',
        { class: 'ev-intro' },
        `Joga ${n} episódios com o seu modelo, sem treinar e sem sorteio (deterministic=True, como o evaluate_policy do SB3), com as sementes ${SEED} a ${SEED + n - 1}, e os mesmos ${n} episódios com um agente que age ao acaso.`,
      ),
      form,
      this.empty,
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
      this.picker.hidden = none;
      this.evalButton.disabled = none;
      this.empty.hidden = !none;
      this.empty.textContent = none
        ? `Você ainda não tem um treino de ${this.info.id} para avaliar. Treine um no playground acima (ou em outra lição) até o fim, ou pare-o quando a curva estiver boa, e aperte “Atualizar a lista”.`
        : '';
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

  /** The student's latest evaluation in this widget, as the server kept it. */
  async restore() {
    if (!this.widget) return;
    try {
      const { evaluations } = await api(`/api/evaluations?widget=${encodeURIComponent(this.widget)}&limit=1`);
      if (evaluations.length && this.result.hidden) {
        const e = evaluations[0];
        this.status.textContent = `A sua última avaliação aqui (${fmt.date(e.created_ms)}).`;
        if ([...this.select.options].some((o) => Number(o.value) === e.job_id)) this.select.value = String(e.job_id);
        this.show(e.job_id, e);
      }
    } catch (error) {
      this.showError(error, 'Não foi possível reencontrar a sua avaliação: ');
    }
  }

  async evaluate() {
    const id = Number(this.select.value);
    if (!id) return;
    const n = this.episodes;
    this.error.hidden = true;
    this.evalButton.disabled = true;
    this.evalButton.textContent = 'Avaliando…';
    this.status.textContent = `Avaliando o treino #${id} em ${n} episódios…`;
    try {
      const evaluation = await api(`/api/jobs/${id}/evaluate`, {
        method: 'POST',
        body: { n_eval_episodes: n, deterministic: true, seed: SEED, n_trajectories: Math.min(MAX_TRAJECTORIES, n), widget: this.widget ?? undefined },
      });
      this.status.textContent = `Avaliação do treino #${id} pronta.`;
      this.show(id, evaluation);
      this.root.dataset.started = 'true';
    } catch (error) {
      this.status.textContent = '';
      this.showError(error);
    } finally {
      this.evalButton.disabled = false;
      this.evalButton.textContent = 'Avaliar';
    }
  }

  show(id, e) {
    const r = e.result;
    const b = e.baseline;
    const n = e.n_eval_episodes;
    const plots = el('div', { class: 'ev-plots' });
    this.result.replaceChildren(
      el('h3', { text: `Treino #${id}, modelo salvo com ${fmt.int(e.num_timesteps)} passos: ${n} episódios, sementes ${e.seed} a ${e.seed + n - 1}` }),
      factList(evaluationFacts(r, b)),
      this.verdict(r, b),
      el('h4', { text: `Os primeiros ${Math.min(n, MAX_TRAJECTORIES)} episódios, lado a lado` }),
      plots,
    );
    this.result.hidden = false;
    const columns = [
      { title: `Seu modelo (treino #${id})`, trajectories: r.trajectories },
      { title: 'Ao acaso (mesmas sementes)', trajectories: b?.trajectories },
    ];
    trajectoryComparison(plots, this.info, columns);
    episodePlayer(plots, this.info, columns);
    if (r.trajectories?.length && Number.isInteger(e.id)) this.recordViewed(e.id, plots);
  }

  /**
   * Tells the server the student saw evaluation `id`'s trajectories (a checklist item counts it),
   * once they are on screen: a restored evaluation far down the page has not been looked at yet.
   */
  recordViewed(id, plots) {
    this.viewed?.disconnect();
    const send = () =>
      api(`/api/evaluations/${id}/trajectories-viewed`, { method: 'POST' }).catch((error) => {
        console.warn('trajetórias vistas não registradas:', error.message);
      });
    if (!('IntersectionObserver' in window)) {
      send();
      return;
    }
    this.viewed = new IntersectionObserver((entries) => {
      if (!entries.some((x) => x.isIntersecting)) return;
      this.viewed.disconnect();
      send();
    });
    this.viewed.observe(plots);
  }

  /** The module's verdict as the module gives it, then what it misses for this env's scale. */
  verdict(r, b) {
    const verdict = moduleVerdict(r.mean_reward);
    return el(
      'div',
      { class: 'ev-verdict' },
      el(
        'p',
        {},
        'Veredito do módulo: ',
        el('strong', { class: 'ev-verdict-label', text: verdict }),
        el('span', { class: 'muted', text: ' (pela recompensa média: > 80 excelente, > 50 bom, > 0 mediano, senão ruim)' }),
      ),
      el('p', { class: 'ev-scale' }, this.scaleNote(r, b)),
    );
  }

  scaleNote(r, b) {
    const info = this.info;
    const intro = 'Essas faixas só servem para uma escala de recompensa. ';
    const threshold = info.reward_threshold;
    if (Number.isFinite(threshold)) {
      // The env says when it counts as solved: that is its scale.
      const solved = r.mean_reward >= threshold;
      let text = `${intro}O ${info.id} conta como resolvido com retorno médio ≥ ${fmt.num(threshold)} (o reward_threshold do Gymnasium, com episódios de até ${fmt.int(info.max_episode_steps)} passos). Por essa escala, ${fmt.num(r.mean_reward)} `;
      text += solved ? 'resolve o ambiente ✓.' : `ainda não resolve o ambiente (faltam ${fmt.num(threshold - r.mean_reward)}).`;
      if (b && threshold > b.mean_reward) {
        const score = (r.mean_reward - b.mean_reward) / (threshold - b.mean_reward);
        text += ` Entre o acaso (0) e o limiar de resolvido (1), a pontuação normalizada é ${fmt.num(score, 2)}.`;
      }
      if (r.mean_reward > 80 && !solved) text += ' O “excelente” do módulo aqui engana.';
      return text;
    }
    if (Number.isFinite(r.success_rate)) {
      let text = `${intro}No ${info.id} o retorno tem outra escala`;
      if (b) text += ` (o robô ao acaso soma ${fmt.num(b.mean_reward)} nestes episódios)`;
      text += `; o que diz se o robô aprendeu é a taxa de sucesso: ${fmt.pct(r.success_rate)} dos episódios chegaram ao objetivo`;
      if (b && Number.isFinite(b.success_rate)) text += `, contra ${fmt.pct(b.success_rate)} do acaso nas mesmas sementes`;
      text += '.';
      if (r.success_rate >= 0.9 && r.mean_reward <= 80) text += ` Um robô que chega quase sempre, e o módulo o chama de “${moduleVerdict(r.mean_reward)}”.`;
      return text;
    }
    let text = `${intro}Compare com a escala de ${info.id}`;
    if (b) text += `: o acaso faz ${fmt.num(b.mean_reward)} nos mesmos episódios`;
    return `${text}.`;
  }
}
