// The checklist as the pages show it: the progress page, lesson 09's checklist widget and the
// instructor's panel. Every status, rule and "what is missing" comes from the server's grader;
// this module only words and lays them out (a status always as text too, never as colour alone).

import { api } from './api.js';
import { el, errorContent, fmt, sentence } from './ui.js';

/** The statuses, as the server names them, with a mark for tight spaces (the grades table). */
export const STATUSES = [
  { id: 'nao_iniciado', label: 'não iniciado', mark: '○' },
  { id: 'em_andamento', label: 'em andamento', mark: '◐' },
  { id: 'concluido', label: 'concluído', mark: '✓' },
  { id: 'revisar', label: 'revisar', mark: '!' },
];

const statusOf = (id) => STATUSES.find((s) => s.id === id) ?? { id, label: id, mark: '?' };

export const statusLabel = (id) => statusOf(id).label;

/** A status as a pill: its mark and its words, coloured by `.grade-<status>`. */
export function gradePill(status, label = statusLabel(status)) {
  return el(
    'span',
    { class: `grade-pill grade-${status}`, dataset: { status } },
    el('span', { class: 'grade-mark', 'aria-hidden': 'true', text: statusOf(status).mark }),
    label,
  );
}

/** Evidence links ("treino 12 (CartPole-v1)"), or '' when the item used none. */
function evidenceList(evidence) {
  if (!evidence?.length) return null;
  return el(
    'p',
    { class: 'item-evidence' },
    el('span', { class: 'muted', text: 'Evidências: ' }),
    evidence.flatMap((e, i) => [i ? ', ' : null, e.href ? el('a', { href: e.href, text: e.label }) : e.label]),
  );
}

/**
 * One item as a card: number and title, status, the rule, what is missing, the instructor's word
 * when an override decides it, the evidence, and (unless `action` is false: the instructor's panel)
 * where to do it. `extra` nodes (the instructor's scores and override form) go at the end.
 */
export function itemCard(item, index, { extra = [], headingLevel = 'h3', action = true } = {}) {
  const done = item.status === 'concluido';
  return el(
    'li',
    { class: `item-card item-${item.status}`, id: `item-${item.item}`, dataset: { item: item.item, status: item.status } },
    el(
      'div',
      { class: 'item-head' },
      el(headingLevel, { class: 'item-title' }, el('span', { class: 'item-number', text: `${index + 1}.` }), ' ', item.title),
      gradePill(item.status, item.status_label),
    ),
    el('p', { class: 'item-rule' }, el('span', { class: 'muted', text: 'Conta como feito: ' }), item.rule),
    item.missing && !done ? el('p', { class: 'item-missing' }, el('strong', { text: 'Falta: ' }), item.missing) : null,
    item.override_comment
      ? el(
          'p',
          { class: 'item-override' },
          el('strong', { text: 'Decidido pelo instrutor: ' }),
          `“${item.override_comment}”`,
          item.rules_status ? el('span', { class: 'muted', text: ` (pelas regras: ${statusLabel(item.rules_status)})` }) : null,
        )
      : null,
    evidenceList(item.evidence),
    action && item.href
      ? el('p', { class: 'item-action' }, el('a', { class: done ? 'item-link' : 'button item-do', href: item.href, text: done ? 'Ver na lição' : 'Fazer agora' }))
      : null,
    extra,
  );
}

/** The first item not done, worded as the next step, with its link; null when all are done. */
function nextStep(items) {
  const index = items.findIndex((i) => i.status !== 'concluido');
  if (index < 0) return null;
  const item = items[index];
  return el(
    'div',
    { class: 'next-step' },
    el('p', { class: 'next-step-title' }, el('span', { class: 'muted', text: 'Próximo passo: ' }), el('strong', { text: `${index + 1}. ${item.title}` })),
    item.missing ? el('p', { text: sentence(item.missing) }) : null,
    el('a', { class: 'button primary', href: item.href, text: 'Fazer agora' }),
  );
}

/** The certificate's part: the link once issued, the button once every item is done, else what is left. */
function certificateBlock(data, rerender) {
  const box = el('div', { class: 'certificate-status' });
  if (data.certificate) {
    box.classList.add('issued');
    box.append(
      el(
        'p',
        {},
        el('strong', { text: 'Certificado emitido ' }),
        `em ${fmt.date(data.certificate.issued_ms)}. `,
        el('a', { href: '/certificado', text: 'Ver, imprimir e compartilhar o certificado' }),
      ),
    );
    return box;
  }
  const left = data.total - data.done;
  if (left > 0) {
    box.append(el('p', { text: `Faltam ${left} ${left === 1 ? 'item' : 'itens'} para o certificado “Criador em Robótica Humanoide”.` }));
    return box;
  }
  const error = el('p', { class: 'form-error', role: 'alert', hidden: true });
  const issue = el('button', { type: 'button', class: 'primary', text: 'Emitir certificado' });
  issue.addEventListener('click', async () => {
    issue.disabled = true;
    error.hidden = true;
    try {
      data.certificate = await api('/api/certificate', { method: 'POST' });
      rerender();
    } catch (e) {
      error.replaceChildren(...errorContent(e));
      error.hidden = false;
      issue.disabled = false;
    }
  });
  box.classList.add('ready');
  box.append(el('p', {}, el('strong', { text: 'Os 11 itens estão concluídos. ' }), 'O certificado é seu: emita-o uma vez e ele fica guardado.'), issue, error);
  return box;
}

/**
 * GET /api/checklist's answer into `container`: the count, the certificate, the next step and the
 * items. Issuing the certificate redraws it in place.
 */
export function renderChecklist(container, data, { headingLevel = 'h3' } = {}) {
  const draw = () => {
    container.replaceChildren(
      el(
        'div',
        { class: 'checklist-summary' },
        el('p', { class: 'checklist-count' }, el('strong', { text: `${data.done} de ${data.total}` }), ' itens do checklist concluídos'),
        el('progress', { max: data.total, value: data.done, 'aria-label': 'Itens do checklist concluídos' }),
        certificateBlock(data, draw),
        nextStep(data.items),
      ),
      el('ol', { class: 'item-list' }, data.items.map((item, i) => itemCard(item, i, { headingLevel }))),
    );
  };
  draw();
}

/** One lesson's progress (an entry of GET /api/progress) in words: read or not, activities done and missing. */
export function lessonMarks(p) {
  const marks = [p.read ? '✓ lida até o fim' : p.opened ? 'aberta, ainda não lida até o fim' : 'não aberta'];
  const done = p.activities.filter((a) => a.done).length;
  if (p.activities.length) {
    const missing = new Map();
    for (const a of p.activities.filter((x) => !x.done)) missing.set(a.asks, (missing.get(a.asks) ?? 0) + 1);
    const list = [...missing].map(([asks, n]) => (n > 1 ? `${n} × ${asks}` : asks)).join('; ');
    marks.push(
      done === p.activities.length
        ? `✓ ${done} de ${p.activities.length} atividades feitas`
        : `${done} de ${p.activities.length} atividades feitas (falta: ${list})`,
    );
  }
  return marks.join(' · ');
}
