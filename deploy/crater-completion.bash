# Bash completion for the crater command-line client: commands, study commands and each
# command's options (as `crater COMMAND --help` lists them), file names where a file is asked.
# Install: copy to /usr/share/bash-completion/completions/crater, or `source` it from ~/.bashrc.

_crater() {
  local cur prev commands study_commands options word i command="" sub=""
  cur="${COMP_WORDS[COMP_CWORD]}"
  prev="${COMP_WORDS[COMP_CWORD - 1]}"
  commands="submit watch list get cancel fetch plot prepare-bed beds study"
  study_commands="submit watch get list cancel table fetch"
  # The command (and study's command) typed so far, skipping the connection flags.
  for ((i = 1; i < COMP_CWORD; i++)); do
    word="${COMP_WORDS[i]}"
    case "$word" in
      --server | --token | --config | --ca) ((i++)) ;;
      -*) ;;
      *)
        if [[ -z "$command" ]]; then
          command="$word"
        elif [[ "$command" == study && -z "$sub" ]]; then
          sub="$word"
        fi
        ;;
    esac
  done
  case "$prev" in
    --config | --ca | -o)
      COMPREPLY=($(compgen -f -- "$cur"))
      return
      ;;
    --server | --token | --request-id) return ;;
    --state)
      COMPREPLY=($(compgen -W "QUEUED RUNNING SUCCEEDED FAILED CANCELLED" -- "$cur"))
      return
      ;;
  esac
  if [[ -z "$command" ]]; then
    if [[ "$cur" == -* ]]; then
      COMPREPLY=($(compgen -W "--server --token --config --tls --ca --help --version" -- "$cur"))
    else
      COMPREPLY=($(compgen -W "$commands" -- "$cur"))
    fi
    return
  fi
  if [[ "$command" == study && -z "$sub" ]]; then
    COMPREPLY=($(compgen -W "$study_commands --help" -- "$cur"))
    return
  fi
  case "$command${sub:+ $sub}" in
    submit | prepare-bed | "study submit") options="--request-id --watch" ;;
    list) options="--state --json" ;;
    get | "study get") options="--json" ;;
    fetch) options="-o --xmf" ;;
    plot | "study fetch") options="-o" ;;
    "study table") options="--csv --points" ;;
    *) options="" ;;
  esac
  if [[ "$cur" == -* ]]; then
    COMPREPLY=($(compgen -W "$options --help" -- "$cur"))
  elif [[ "$command" == submit || "$command" == prepare-bed || "$sub" == submit ]]; then
    COMPREPLY=($(compgen -f -- "$cur"))
  fi
}

complete -o filenames -F _crater crater
