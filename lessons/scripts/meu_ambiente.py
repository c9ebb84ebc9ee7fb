# MeuAmbiente, o modelo da Parte 3.1 do módulo, sem a classe: cada método
# virou uma função que recebe self. Preencha a recompensa e o fim do episódio.

def __init__(self):
    # Define espaço de ações
    # Exemplo: 2 ações contínuas (velocidade linear e angular)
    self.action_space = spaces.Box(
        low=np.array([-1.0, -1.0]),
        high=np.array([1.0, 1.0]),
        dtype=np.float32
    )

    # Define espaço de observações
    # Exemplo: posição x, y, ângulo
    self.observation_space = spaces.Box(
        low=np.array([-10, -10, -np.pi]),
        high=np.array([10, 10, np.pi]),
        dtype=np.float32
    )


def reset(self, seed=None, options=None):
    """Reseta ambiente para estado inicial; devolve (observação, info)."""
    # Inicializa estado
    self.state = np.array([0.0, 0.0, 0.0])  # [x, y, theta]

    return self.state, {}


def step(self, action):
    """Executa a ação; devolve (observação, recompensa, terminated, truncated, info)."""
    # Executa ação (simula movimento)
    vel_linear = action[0]
    vel_angular = action[1]

    # Atualiza estado (simplificado)
    dt = 0.1
    self.state[0] += vel_linear * np.cos(self.state[2]) * dt  # x
    self.state[1] += vel_linear * np.sin(self.state[2]) * dt  # y
    self.state[2] += vel_angular * dt  # theta
    self.state[2] = np.arctan2(np.sin(self.state[2]), np.cos(self.state[2]))

    # Calcula recompensa
    reward = _calcular_recompensa(self)

    # Verifica se terminou
    terminated = _check_terminado(self)
    truncated = False

    return self.state, reward, terminated, truncated, {}


def _calcular_recompensa(self):
    """Implementa lógica de recompensa"""
    # Exemplo simples
    return -0.1  # Penalidade por timestep


def _check_terminado(self):
    """Verifica se episódio terminou"""
    # Exemplo: termina se sair de limites
    x, y, _ = self.state
    if abs(x) > 10 or abs(y) > 10:
        return True
    return False
