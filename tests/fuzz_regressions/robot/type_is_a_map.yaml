name: x
modules: [{type: {a: 1}}]
home: [0]
