re: &x
  y: *x
