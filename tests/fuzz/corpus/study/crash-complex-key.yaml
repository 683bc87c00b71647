? Tner's : 1}
tasks_config:
  fixn prer's e# Then backend., pretrain runner's(x#t