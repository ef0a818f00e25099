# The paper's claims, each with its source figure and the computed quantity it is checked against.
# Metrics (per seed, from episodes.csv):
#   convergence   first episode after which the moving-average raw return (smoothing_window episodes)
#                 stays above the task's success threshold; NaN if it never settles there
#   last_advice   last training episode in which any advice was given (0 if none; unknown if the
#                 run still gave advice in its last 10% of episodes: it had not stopped)
#   advice_total  advice given over the whole run
#   final_score   expert-normalised final deterministic evaluation return
# Kinds and verdicts (95% bootstrap intervals over seeds):
#   value:  reproduced if the paper's value lies in our interval widened by `tolerance` x paper value;
#           not reproduced if it lies outside; not enough budget/seeds if any seed has no value
#           (never converged, or still advised, within the budget) or fewer than 3 seeds ran
#   less:   metric(method) < metric(versus): reproduced if the interval of versus - method is above 0,
#           not reproduced if it is below 0, otherwise (or with fewer than 3 seeds) not enough to say
#   close:  |final_score(method) - final_score(versus)| <= tolerance: reproduced if the interval of the
#           difference lies inside +-tolerance, not reproduced if it lies outside, otherwise not enough
- {id: pendulum_faster, task: pendulum, source: Fig. 4, kind: less, metric: convergence, method: qdp-hrl, versus: td3,
   text: "QDP-HRL converges faster than TD3 on Pendulum"}
- {id: lunar_conv_qdp, task: lunarlander, source: Fig. 8, kind: value, metric: convergence, method: qdp-hrl,
   paper_value: 120, tolerance: 0.25, text: "QDP-HRL converges in about 120 episodes"}
- {id: lunar_conv_phrl, task: lunarlander, source: Fig. 8, kind: value, metric: convergence, method: phrl,
   paper_value: 250, tolerance: 0.25, text: "PHRL converges in about 250 episodes"}
- {id: lunar_conv_td3, task: lunarlander, source: Fig. 8, kind: value, metric: convergence, method: td3,
   paper_value: 250, tolerance: 0.25, text: "TD3 converges in about 250 episodes"}
- {id: lunar_advice_qdp, task: lunarlander, source: Fig. 10, kind: value, metric: last_advice, method: qdp-hrl,
   paper_value: 50, tolerance: 0.25, text: "QDP-HRL's advice stops after about 50 episodes"}
- {id: lunar_advice_phrl, task: lunarlander, source: Fig. 10, kind: value, metric: last_advice, method: phrl,
   paper_value: 200, tolerance: 0.25, text: "PHRL's advice stops after about 200 episodes"}
- {id: lunar_advice_sub, task: lunarlander, source: Fig. 10, kind: value, metric: last_advice, method: qdp-subhrl,
   paper_value: 50, tolerance: 0.25, text: "QDP-subHRL's advice stops after about 50 episodes"}
- {id: lunar_sub_close, task: lunarlander, source: Fig. 8, kind: close, metric: final_score, method: qdp-subhrl,
   versus: qdp-hrl, tolerance: 0.1, text: "QDP-subHRL performs close to QDP-HRL"}
- {id: walker_conv_qdp, task: walker2d, source: Fig. 16, kind: value, metric: convergence, method: qdp-hrl,
   paper_value: 1000, tolerance: 0.25, text: "QDP-HRL converges in about 1000 episodes"}
- {id: walker_conv_phrl, task: walker2d, source: Fig. 16, kind: value, metric: convergence, method: phrl,
   paper_value: 2000, tolerance: 0.25, text: "PHRL needs about 2000 episodes"}
- {id: walker_conv_td3, task: walker2d, source: Fig. 16, kind: value, metric: convergence, method: td3,
   paper_value: 2800, tolerance: 0.25, text: "TD3 needs about 2800 episodes"}
- {id: walker_advice_qdp, task: walker2d, source: Fig. 18, kind: value, metric: last_advice, method: qdp-hrl,
   paper_value: 700, tolerance: 0.25, text: "QDP-HRL's advice stops after about 700 episodes"}
- {id: walker_advice_phrl, task: walker2d, source: Fig. 18, kind: value, metric: last_advice, method: phrl,
   paper_value: 1500, tolerance: 0.25, text: "PHRL's advice stops after about 1500 episodes"}
- {id: fewer_pendulum, task: pendulum, source: Fig. 6, kind: less, metric: advice_total, method: qdp-hrl,
   versus: phrl, text: "QDP-HRL needs fewer suggestions than PHRL (Pendulum)"}
- {id: fewer_lunar, task: lunarlander, source: Fig. 10, kind: less, metric: advice_total, method: qdp-hrl,
   versus: phrl, text: "QDP-HRL needs fewer suggestions than PHRL (LunarLander)"}
- {id: fewer_hardcore, task: bipedal_hardcore, source: Fig. 14, kind: less, metric: advice_total, method: qdp-hrl,
   versus: phrl, text: "QDP-HRL needs fewer suggestions than PHRL (BipedalWalker hardcore)"}
- {id: fewer_walker, task: walker2d, source: Fig. 18, kind: less, metric: advice_total, method: qdp-hrl,
   versus: phrl, text: "QDP-HRL needs fewer suggestions than PHRL (Walker2d)"}
