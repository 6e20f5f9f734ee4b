namespace armtrack {}
