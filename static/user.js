// The student's name, chosen in the page header: the owner of their jobs and of their progress
// (the server computes the progress; the name only says whose it is). Loaded on every page.

import { api, ApiError, currentUser, setUser } from './api.js';
import { el } from './ui.js';

const MAX_CHARS = 64;

function mount(slot) {
  const label = el('span', { class: 'user-name' });
  const change = el('button', { type: 'button', class: 'user-change' });
  const input = el('input', {
    type: 'text', id: 'user-input', maxlength: MAX_CHARS, autocomplete: 'name',
    placeholder: 'Seu nome', 'aria-label': 'Seu nome, para guardar seus treinos e seu progresso',
  });
  const form = el('form', { class: 'user-form', hidden: true }, input, el('button', { type: 'submit', text: 'OK' }));
  const show = () => {
    const name = currentUser();
    label.textContent = name ? `Olá, ${name}` : 'Sem nome: treinos anônimos';
    change.textContent = name ? 'trocar' : 'escolher nome';
    form.hidden = true;
    change.hidden = false;
  };
  change.addEventListener('click', () => {
    form.hidden = false;
    change.hidden = true;
    input.value = currentUser();
    input.focus();
  });
  form.addEventListener('submit', (event) => {
    event.preventDefault();
    setUser(input.value.trim().slice(0, MAX_CHARS));
    show();
  });
  slot.replaceChildren(label, change, form);
  show();
}

/** Tells the server the student opened this lesson (the index's "lida"). */
async function recordVisit() {
  const lesson = document.querySelector('article.lesson[data-slug]');
  if (!lesson || !currentUser()) return;
  try {
    await api('/api/progress/visits', { method: 'POST', body: { slug: lesson.dataset.slug } });
  } catch (error) {
    if (!(error instanceof ApiError)) throw error;
    console.warn('progresso não registrado:', error.message);
  }
}

const slot = document.getElementById('user-slot');
if (slot) mount(slot);
recordVisit();
window.addEventListener('reforco:user', recordVisit);
