batch_size: 128
cg_damping: 0.1
cg_max_steps: 25
chunk_timesteps: 102400
gae_lambda: 0.95
gamma: 0.99
learning_rate: 0.001
n_critic_updates: 20
n_envs: 2
n_steps: 1024
net_arch:
- 64
- 64
seed: 0
target_kl: 0.01
task: reacher
threads: 1
total_timesteps: 1000000
