name: "a\0b\x07"
description: "\u2028"
