name: passive
modules: [{link: 0.3}]
home: []
