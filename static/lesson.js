// Mounts the widgets a lesson places: each `[data-widget]` placeholder gets the module of its kind.

import { el } from './ui.js';
import { mountPlayground } from './playground.js';

const WIDGETS = {
  playground: mountPlayground,
};

for (const node of document.querySelectorAll('[data-widget]')) {
  const mount = WIDGETS[node.dataset.widget];
  const fail = (message) => node.replaceChildren(el('p', { class: 'form-error', role: 'alert', text: message }));
  if (!mount) {
    fail(`Este tipo de widget (“${node.dataset.widget}”) não existe nesta versão do Reforço.`);
    continue;
  }
  mount(node).catch((error) => {
    console.error(error);
    fail(`O widget não pôde ser montado: ${error.message}`);
  });
}
