# anchors and a comment
re: &r {count: 4}
wsu: *r
