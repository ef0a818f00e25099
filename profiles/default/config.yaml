# Local execution: two cores, one core per job (each job sets torch threads to its `threads`).
cores: 2
printshellcmds: true
rerun-incomplete: true
